"""Compiled CPU updates of the stacked networks: PPO's Eq. 13 and the discriminators' loss.

A minibatch of 128 pairs through 8-64-64-10 networks is too small for torch's autograd: its
per-operation overhead, not arithmetic, sets the time (~1-2 ms per update at 7-17 GFLOP/s here).
These kernels do one whole rollout's updates in one call: for each network row of the stacked
layout (run, agent), every minibatch step's forward pass, loss gradient, backward pass, gradient
clipping and Adam step, with the matrix products in BLAS. Each row is computed on its own from
its own data, so a run's result does not depend on which other runs share the call.

The arithmetic is ``ppo.update_autograd``'s and ``discriminator.update_autograd``'s (the readable,
device-generic reference; ``tests/test_kernels.py`` checks the two agree), and Adam is
``torch.optim.Adam``'s: m = b1 m + (1 - b1) g, v = b2 v + (1 - b2) g^2,
p -= lr / (1 - b1^t) * m / (sqrt(v) / sqrt(1 - b2^t) + eps).

Parameters are passed as tuples of the stacked layers (n, fan_in, fan_out) and biases
(n, 1, fan_out): NumPy views of the torch parameters and of the optimiser's moments, updated in
place. Hidden layers use ReLU or tanh (``ACTIVATION_CODES``). An update takes its arguments in
named tuples (numba types them field by field): the optimiser's state (``AdamState``), the
rollout's data (``PPOData``, ``DiscriminatorData``) and the loss's settings (``PPOParams``).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
import scipy.linalg.cython_blas  # noqa: F401  (numba's np.dot calls this BLAS)
from threadpoolctl import threadpool_limits

from auvpaper._jit import learner_kernel

ACTIVATION_CODES = {"relu": 0, "tanh": 1}  # networks.activation -> the kernels' code


def limit_blas_threads(threads: int):
    """Use ``threads`` BLAS threads (a job's share of the cores; OpenBLAS would take them all)."""
    return threadpool_limits(limits=threads, user_api="blas")


class AdamState(NamedTuple):
    """A ``StackedAdam``'s state for a compiled update (``StackedAdam.kernel_state``): the
    stacked weights and biases and their first and second moments (tuples of NumPy views,
    updated in place), per network row the steps taken so far, the learning rate and the
    number of steps to take now, and Adam's constants."""

    ws: tuple
    bs: tuple
    mw: tuple
    vw: tuple
    mb: tuple
    vb: tuple
    steps: np.ndarray
    lrs: np.ndarray
    counts: np.ndarray
    b1: float
    b2: float
    eps: float


class PPOData(NamedTuple):
    """One rollout for ``ppo_update``, per actor row r: ``draws[r, u]`` picks step u's
    minibatch; observations (R, M, obs), actions, their old log-probabilities, advantages and
    returns (R, M); ``logit_mask[r]`` (width,) adds -1e9 to the actions the row's agent lacks."""

    draws: np.ndarray
    obs: np.ndarray
    actions: np.ndarray
    old_logp: np.ndarray
    advantages: np.ndarray
    returns: np.ndarray
    logit_mask: np.ndarray


class PPOParams(NamedTuple):
    """Eq. 13's settings (``PPOSettings``) and the networks' shape for ``ppo_update``."""

    size: int  # minibatch pairs per step
    clip: float
    value_coef: float
    entropy_coef: float
    max_grad_norm: float
    normalize: bool  # advantages normalised per minibatch
    activation: int  # ACTIVATION_CODES
    actor_inputs: int  # the observation's first entries an actor sees


class DiscriminatorData(NamedTuple):
    """One rollout's pairs for ``discriminator_update``, per row r and step u: the policy pairs
    ``policy_idx[r, u]`` of ``policy_obs`` (R, M, obs) and ``policy_actions`` (R, M), and the
    expert pairs ``expert_obs[r, u]`` (B, obs), ``expert_actions[r, u]`` (B,)."""

    policy_idx: np.ndarray
    policy_obs: np.ndarray
    policy_actions: np.ndarray
    expert_obs: np.ndarray
    expert_actions: np.ndarray


@learner_kernel
def _forward(ws, bs, net, x, activation):
    """Activations of MLP ``net`` on x (B, in): [x, h1, ..., out]; hidden layers ReLU
    (``activation`` 0) or tanh (1). The bias and the activation are applied in place in one
    pass over the product (no temporaries); the same arithmetic as ``h @ W + b`` then ReLU."""
    hs = [x]
    h = x
    last = len(ws) - 1
    for k in range(len(ws)):
        z = np.dot(h, ws[k][net])
        b = bs[k][net][0]
        n, m = z.shape
        if k == last:
            for i in range(n):
                for j in range(m):
                    z[i, j] += b[j]
        elif activation == 0:
            zero = np.float32(0.0)
            for i in range(n):
                for j in range(m):
                    v = z[i, j] + b[j]
                    z[i, j] = v if v > zero else zero
        else:
            for i in range(n):
                for j in range(m):
                    z[i, j] = np.tanh(z[i, j] + b[j])
        hs.append(z)
        h = z
    return hs


@learner_kernel
def _backward(ws, net, hs, g, activation):
    """Gradients of the weights and biases of MLP ``net`` from dLoss/dOut ``g`` (B, out), given
    its activations ``hs``; returns (weight grads, bias grads, squared norm). ReLU's mask is a
    select, not a branch (a branch on the sign of random activations mispredicts half the time:
    measured, that pass cost as much as a matrix product); bias gradients are summed row by
    row, in the order of ``g.sum(axis=0)``."""
    gws = []
    gbs = []
    zero = np.float32(0.0)
    for k in range(len(ws) - 1, -1, -1):
        gws.append(np.dot(hs[k].T, g))
        n, m = g.shape
        gb = np.zeros(m, dtype=np.float32)
        for i in range(n):
            for j in range(m):
                gb[j] += g[i, j]
        gbs.append(gb)
        if k > 0:
            g = np.dot(g, ws[k][net].T)
            h = hs[k]
            n, m = g.shape
            if activation == 0:
                for i in range(n):
                    for j in range(m):
                        g[i, j] = g[i, j] if h[i, j] > zero else zero
            else:
                for i in range(n):
                    for j in range(m):
                        g[i, j] *= np.float32(1.0) - h[i, j] * h[i, j]
    gws.reverse()
    gbs.reverse()
    square = 0.0
    for k in range(len(gws)):
        square += _square_sum(gws[k].ravel()) + _square_sum(gbs[k])
    return gws, gbs, square


@learner_kernel
def _square_sum(x):
    """Sum of x^2 in float64, in eight interleaved partial sums: one running sum waits on
    every addition (with the cheaper minibatch pick, the PPO step 1.11x faster: CHANGELOG.md)."""
    acc = np.zeros(8)
    full = x.size - x.size % 8
    for i in range(0, full, 8):
        for k in range(8):
            v = np.float64(x[i + k])
            acc[k] += v * v
    for i in range(full, x.size):
        v = np.float64(x[i])
        acc[0] += v * v
    return ((acc[0] + acc[4]) + (acc[1] + acc[5])) + ((acc[2] + acc[6]) + (acc[3] + acc[7]))


@learner_kernel
def _log_softmax(logits, mask, out):
    """out = log-softmax(logits + mask) of one row; the mask adds -1e9 to missing actions."""
    top = np.float32(-np.inf)
    for k in range(out.size):
        out[k] = logits[k] + mask[k]
        top = max(top, out[k])
    total = np.float32(0.0)
    for k in range(out.size):
        total += np.exp(out[k] - top)
    lse = top + np.log(total)
    for k in range(out.size):
        out[k] -= lse


@learner_kernel
def _adam_tensor(p, m, v, grad, scale, step_size, root_bc2, b1, b2, eps):
    """Adam on one contiguous tensor, in place (float32 arithmetic, as torch's)."""
    p, m, v, grad = p.ravel(), m.ravel(), v.ravel(), grad.ravel()
    c1, c2 = np.float32(1.0) - b1, np.float32(1.0) - b2
    for i in range(p.size):
        g = grad[i] * scale
        m[i] = b1 * m[i] + c1 * g
        v[i] = b2 * v[i] + c2 * g * g
        p[i] -= step_size * m[i] / (np.sqrt(v[i]) / root_bc2 + eps)


@learner_kernel
def _adam(ws, bs, mw, vw, mb, vb, net, gws, gbs, scale, lr, step, b1, b2, eps):
    """One Adam step (step count ``step``, already incremented) of MLP ``net`` on its
    gradients times ``scale``."""
    step_size = np.float32(lr / (1.0 - b1 ** step))
    root_bc2 = np.float32(np.sqrt(1.0 - b2 ** step))
    f1, f2, e, s = np.float32(b1), np.float32(b2), np.float32(eps), np.float32(scale)
    for k in range(len(ws)):
        _adam_tensor(ws[k][net], mw[k][net], vw[k][net], gws[k], s, step_size, root_bc2,
                     f1, f2, e)
        _adam_tensor(bs[k][net][0], mb[k][net][0], vb[k][net][0], gbs[k], s, step_size,
                     root_bc2, f1, f2, e)


@learner_kernel
def smallest(draws, size):
    """``np.argsort(draws, kind="mergesort")[:size]`` without sorting all of ``draws``: the
    indices of its ``size`` smallest entries by value, ties by index. A selection finds the
    size-th smallest value, then only the picked entries are sorted (stably, gathered in index
    order): the same indices in the same order at a third of the cost for 128 of 512. Written
    out rather than with ``np.partition`` and ``np.argsort``, whose numba versions took 8 s of
    a fresh clone's compiling (measured 2026-12-21); these loops take a fraction of one."""
    n = min(size, draws.size)
    idx = np.empty(n, dtype=np.int64)
    picked = np.empty(n, dtype=draws.dtype)
    if n == draws.size:
        for i in range(n):
            idx[i] = i
            picked[i] = draws[i]
        return _stable_order(picked, idx)
    kth = _kth_smallest(draws.copy(), n - 1)
    ties = n
    for x in draws:
        if x < kth:
            ties -= 1
    j = 0
    for i in range(draws.size):
        x = draws[i]
        if x < kth or (x == kth and ties > 0):
            if x == kth:
                ties -= 1
            idx[j] = i
            picked[j] = x
            j += 1
    return _stable_order(picked, idx)


@learner_kernel
def _kth_smallest(a, k):
    """The k-th smallest value of ``a`` (0-based), reordering ``a`` in place: Wirth's
    selection (Hoare's partition around ``a[k]``, narrowed to the side that holds k)."""
    lo, hi = 0, a.size - 1
    while lo < hi:
        pivot = a[k]
        i, j = lo, hi
        while i <= j:
            while a[i] < pivot:
                i += 1
            while pivot < a[j]:
                j -= 1
            if i <= j:
                a[i], a[j] = a[j], a[i]
                i += 1
                j -= 1
        if j < k:
            lo = i
        if k < i:
            hi = j
    return a[k]


@learner_kernel
def _stable_order(keys, idx):
    """``idx`` ordered by ``keys``, equal keys keeping their order: a bottom-up merge sort."""
    n = keys.size
    src_k, src_i = keys.copy(), idx.copy()
    dst_k, dst_i = np.empty_like(src_k), np.empty_like(src_i)
    width = 1
    while width < n:
        for lo in range(0, n, 2 * width):
            mid = min(lo + width, n)
            hi = min(lo + 2 * width, n)
            i, j = lo, mid
            for o in range(lo, hi):
                if i < mid and (j >= hi or not src_k[j] < src_k[i]):
                    dst_k[o], dst_i[o] = src_k[i], src_i[i]
                    i += 1
                else:
                    dst_k[o], dst_i[o] = src_k[j], src_i[j]
                    j += 1
        src_k, dst_k = dst_k, src_k
        src_i, dst_i = dst_i, src_i
        width *= 2
    return src_i


@learner_kernel
def ppo_update(adam, data, params, stats):
    """Every minibatch step of one rollout (``PPOData``) for the stacked actor-critics
    (``AdamState``), Eq. 13 with ``PPOParams``.

    Row r < R = counts.size is an actor (agent r % A of run r // A; ``logit_mask[r]`` adds
    -1e9 to the actions it lacks); its critic is row R + r. The actors see the first
    ``actor_inputs`` entries of an observation, the rest as zeros (a centralised critic's
    joint observation, MAPPO: the actors' weights on the rest then get no gradient).
    Row r makes ``counts[r]`` steps; step u takes the pairs at the ``size`` smallest of
    ``draws[r, u]`` (a stable sort), Adam step counts ``steps[r] + 1, ...``, learning rate
    ``lrs[r]``. ``stats[r]`` gets the sums over its steps of: policy loss, value loss, entropy,
    clip fraction, approx-KL, actor and critic gradient norms before clipping.

    Long because it is one compiled pass (numba): split into calls, every piece would take
    the same two dozen arrays again."""
    ws, bs, mw, vw, mb, vb, steps, lrs, counts, b1, b2, eps = adam
    draws, obs, actions, old_logp, advantages, returns, logit_mask = data
    size, clip, value_coef, entropy_coef, max_grad_norm, normalize, activation, actor_inputs = (
        params)
    rows = counts.size
    width = logit_mask.shape[1]
    for r in range(rows):
        mask = logit_mask[r]
        for u in range(counts[r]):
            pick = smallest(draws[r, u], size)
            x = np.empty((size, obs.shape[2]), dtype=np.float32)
            adv = np.empty(size, dtype=np.float32)
            for i in range(size):
                x[i] = obs[r, pick[i]]
                adv[i] = advantages[r, pick[i]]
            if normalize:
                mean = adv.mean()
                std = np.sqrt(((adv - mean) ** 2).sum() / np.float32(size - 1))
                adv = (adv - mean) / (std + np.float32(1e-8))
            xa = x
            if actor_inputs < x.shape[1]:
                xa = x.copy()
                xa[:, actor_inputs:] = np.float32(0.0)
            ha = _forward(ws, bs, r, xa, activation)
            hc = _forward(ws, bs, rows + r, x, activation)
            logits = ha[-1]
            values = hc[-1]
            g_actor = np.zeros((size, width), dtype=np.float32)
            g_critic = np.zeros((size, width), dtype=np.float32)
            policy_loss = 0.0
            value_loss = 0.0
            entropy = 0.0
            clipped = 0.0
            approx_kl = 0.0
            inv = np.float32(1.0 / size)
            low, high = np.float32(1.0 - clip), np.float32(1.0 + clip)
            c_ent = np.float32(entropy_coef) * inv
            p = np.empty(width, dtype=np.float32)
            logp_all = np.empty(width, dtype=np.float32)
            for i in range(size):
                _log_softmax(logits[i], mask, logp_all)
                h_i = np.float32(0.0)
                for k in range(width):
                    p[k] = np.exp(logp_all[k])
                    h_i -= p[k] * logp_all[k]
                entropy += h_i
                a = actions[r, pick[i]]
                log_ratio = logp_all[a] - old_logp[r, pick[i]]
                ratio = np.exp(log_ratio)
                clamped = min(max(ratio, low), high)
                plain, cut = ratio * adv[i], clamped * adv[i]
                policy_loss -= min(plain, cut)
                # d(-surrogate)/d logp: the unclipped branch (or a tie) carries the gradient
                d_logp = -adv[i] * ratio * inv if plain <= cut else np.float32(0.0)
                for k in range(width):
                    g_actor[i, k] = -d_logp * p[k] + c_ent * p[k] * (logp_all[k] + h_i)
                g_actor[i, a] += d_logp
                err = values[i, 0] - returns[r, pick[i]]
                value_loss += 0.5 * err * err
                g_critic[i, 0] = np.float32(value_coef) * err * inv
                if abs(ratio - 1.0) > clip:
                    clipped += 1.0
                approx_kl += (ratio - 1.0) - log_ratio
            gwa, gba, sq_a = _backward(ws, r, ha, g_actor, activation)
            gwc, gbc, sq_c = _backward(ws, rows + r, hc, g_critic, activation)
            norm_a, norm_c = np.sqrt(sq_a), np.sqrt(sq_c)
            step = steps[r] + u + 1.0
            _adam(ws, bs, mw, vw, mb, vb, r, gwa, gba,
                  min(1.0, max_grad_norm / (norm_a + 1e-6)), lrs[r], step, b1, b2, eps)
            _adam(ws, bs, mw, vw, mb, vb, rows + r, gwc, gbc,
                  min(1.0, max_grad_norm / (norm_c + 1e-6)), lrs[r], step, b1, b2, eps)
            stats[r, 0] += policy_loss / size
            stats[r, 1] += value_loss / size
            stats[r, 2] += entropy / size
            stats[r, 3] += clipped / size
            stats[r, 4] += approx_kl / size
            stats[r, 5] += norm_a
            stats[r, 6] += norm_c


@learner_kernel
def _pair_input(x, obs, action):
    """A discriminator's input row x (zeros) from a pair: (observation, one-hot action)."""
    o = obs.size
    x[:o] = obs
    x[o + action] = 1.0


@learner_kernel
def discriminator_logits(ws, bs, obs, actions, width, activation, out):
    """out[r, i] = the logit of discriminator r for pair i (obs (R, M, o), actions (R, M)):
    the policy's GAIL reward of a rollout, without autograd's copies and torch's slower
    products for these shapes."""
    o = obs.shape[2]
    for r in range(obs.shape[0]):
        x = np.zeros((obs.shape[1], o + width), dtype=np.float32)
        for i in range(obs.shape[1]):
            _pair_input(x[i], obs[r, i], actions[r, i])
        _first_output(ws, bs, r, x, activation, out[r])


@learner_kernel
def discriminator_update(adam, data, width, activation, stats):
    """Every discriminator step of one rollout (``DiscriminatorData``) for the stacked
    discriminators (``AdamState``, one per row); ``width`` actions one-hot, ``activation`` an
    ``ACTIVATION_CODES`` value.

    Step u of row r: binary cross-entropy of expert pairs ``expert_obs/actions[r, u]`` (label 1)
    against the policy pairs ``policy_idx[r, u]`` of the rollout (label 0), both halves' means
    added, then Adam. Inputs are (normalised observation, one-hot action). ``stats[r]`` gets the
    sums of: loss, expert accuracy (logit > 0), policy accuracy (logit < 0).
    """
    ws, bs, mw, vw, mb, vb, steps, lrs, counts, b1, b2, eps = adam
    policy_idx, policy_obs, policy_actions, expert_obs, expert_actions = data
    rows = counts.size
    o = policy_obs.shape[2]
    b = expert_obs.shape[2]
    for r in range(rows):
        for u in range(counts[r]):
            x = np.zeros((2 * b, o + width), dtype=np.float32)
            for i in range(b):
                _pair_input(x[i], expert_obs[r, u, i], expert_actions[r, u, i])
                j = policy_idx[r, u, i]
                _pair_input(x[b + i], policy_obs[r, j], policy_actions[r, j])
            hs = _forward(ws, bs, r, x, activation)
            logits = hs[-1][:, 0]
            g = np.empty((2 * b, 1), dtype=np.float32)
            loss = 0.0
            right_e = 0.0
            right_p = 0.0
            inv = np.float32(1.0 / b)
            for i in range(2 * b):
                s = logits[i]
                sig = np.float32(1.0 / (1.0 + np.exp(-s)))
                softplus = max(s, 0.0) + np.log1p(np.exp(-abs(s)))
                if i < b:  # expert, label 1: log(1 + e^-s)
                    loss += softplus - s
                    g[i, 0] = (sig - np.float32(1.0)) * inv
                    right_e += 1.0 if s > 0 else 0.0
                else:  # policy, label 0: log(1 + e^s)
                    loss += softplus
                    g[i, 0] = sig * inv
                    right_p += 1.0 if s < 0 else 0.0
            gws, gbs, _ = _backward(ws, r, hs, g, activation)
            _adam(ws, bs, mw, vw, mb, vb, r, gws, gbs, 1.0, lrs[r], steps[r] + u + 1.0,
                  b1, b2, eps)
            stats[r, 0] += loss / b
            stats[r, 1] += right_e / b
            stats[r, 2] += right_p / b


@learner_kernel
def critic_values(ws, bs, first, obs, activation, out):
    """out[r, i] = the first output of network ``first + r`` on obs[r, i] (obs (R, B, in)):
    the critics' values of a rollout (an actor-critic's critics follow its R actors)."""
    for r in range(obs.shape[0]):
        _first_output(ws, bs, first + r, obs[r], activation, out[r])


@learner_kernel
def _first_output(ws, bs, net, x, activation, out):
    """out[i] = the first output of MLP ``net`` on x[i] (a critic's value, a discriminator's
    logit)."""
    last = _forward(ws, bs, net, x, activation)[-1]
    for i in range(x.shape[0]):
        out[i] = last[i, 0]


@learner_kernel
def sample_actions(ws, bs, obs, uniform, logit_mask, last_action, activation, actions, logp):
    """Actions by inverse CDF and their log-probabilities for the actor rows r < R = obs.shape[0]
    (obs (R, B, in), uniform draws (R, B) in [0, 1)): the action is the number of cumulative
    probabilities <= the draw, capped at ``last_action[r]`` (rounding may leave cdf[-1] < 1)."""
    width = logit_mask.shape[1]
    z = np.empty(width, dtype=np.float32)  # one row's log-probabilities
    for r in range(obs.shape[0]):
        logits = _forward(ws, bs, r, obs[r], activation)[-1]
        for i in range(obs.shape[1]):
            _log_softmax(logits[i], logit_mask[r], z)
            cdf = np.float32(0.0)
            a = 0
            for k in range(width):
                cdf += np.exp(z[k])
                if cdf <= uniform[r, i]:
                    a += 1
            a = min(a, last_action[r])
            actions[r, i] = a
            logp[r, i] = z[a]
