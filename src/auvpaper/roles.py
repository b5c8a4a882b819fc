"""Which methods the claims, Table 3 and the figures compare (config ``roles``).

The paper's comparisons are written in terms of roles (MAGAIL with optimal demonstrations
against the IPPO baseline, ...); config ``roles`` names the method (a key of ``methods``) that
plays each one, so the claims code and the figures never spell a method name.
"""

from __future__ import annotations

from dataclasses import fields
from typing import Any

from auvpaper.config import Roles  # the typed config section (config key roles)

# role -> the method kinds that may play it
KINDS = {
    "imitation_optimal": ("magail",),
    "imitation_suboptimal": ("magail",),
    "baseline": ("ippo",),
    "ablation": ("magail",),
    "strong_baseline": ("ippo",),
    "cloning": ("bc",),
}
OPTIONAL = ("strong_baseline", "cloning")


def roles_from_config(roles: dict[str, Any], methods: dict[str, Any],
                      source: str = "config") -> Roles:
    """Build :class:`Roles` from config ``roles`` and check every name against ``methods``
    (its key and kind); errors name the ``roles`` key."""
    known = {f.name for f in fields(Roles)}
    extra = sorted(set(roles) - known)
    if extra:
        raise ValueError(f"{source}: unknown role(s) {extra} under roles (known: {sorted(known)})")
    for role in known - set(OPTIONAL):
        if roles.get(role) is None:
            raise ValueError(f"{source}: config key roles.{role} is missing")
    for role, method in roles.items():
        if method is None:
            continue
        if method not in methods:
            raise ValueError(f"{source}: config key roles.{role}: unknown method {method!r} "
                             f"(methods: {', '.join(methods)})")
        kind = methods[method].get("kind")
        if kind not in KINDS[role]:
            raise ValueError(f"{source}: config key roles.{role}: method {method!r} is of kind "
                             f"{kind!r}, the role needs {' or '.join(KINDS[role])}")
    return Roles(**{k: v for k, v in roles.items() if v is not None})
