"""Which methods the claims, Table 3 and the figures compare (config ``roles``).

The paper's comparisons are written in terms of roles (MAGAIL with optimal demonstrations
against the IPPO baseline, ...); config ``roles`` names the method (a key of ``methods``) that
plays each one, so the claims code and the figures never spell a method name.
"""

from __future__ import annotations

from dataclasses import dataclass, fields
from typing import Any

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


@dataclass(frozen=True)
class Roles:
    imitation_optimal: str     # MAGAIL with optimal demonstrations (Fig 8, Table 3, Fig 9-13)
    imitation_suboptimal: str  # MAGAIL with sub-optimal demonstrations (Fig 8, C3, C4)
    baseline: str              # the paper's IPPO (Fig 8, Table 3, Fig 9-13)
    ablation: str              # original MAGAIL with uniform expert sampling (C11)
    strong_baseline: str | None = None  # IPPO with the experts' settings (extra Fig 8 panel)
    cloning: str | None = None          # behaviour cloning (extra Fig 8 panel)

    def paper_methods(self) -> list[str]:
        """Fig 8's paper panels."""
        return [self.imitation_optimal, self.imitation_suboptimal, self.baseline]

    def extra_methods(self) -> list[str]:
        """Fig 8's extra figure: the ablation and the baselines beyond the paper."""
        return [m for m in (self.imitation_optimal, self.ablation, self.strong_baseline)
                if m is not None]

    def all_methods(self) -> list[str]:
        return list(dict.fromkeys(m for f in fields(self) if (m := getattr(self, f.name))))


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
