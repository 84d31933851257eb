"""Attack jobs: one attack on one victim target, stored as its curve and summary; MuJoCo attacks are resumable
runs named by what defines them (``attack_digest``). An attack job gets its victim as a ``VictimRef`` and its
results root as a value, and loads the victim itself, wherever it runs."""
from __future__ import annotations

from dataclasses import asdict, dataclass
from functools import partial
from pathlib import Path
from typing import Any

from attacks import ATTACKS
from attacks.base import AttackConfig, ResumableAttack
from bench.core.errors import BenchError
from bench.core.families import ATTACK_SEEDS, attack_defaults, family, family_name
from bench.core.policy import Policy
from bench.core.store import Run, read_json, write_csv, write_json
from bench.jobs.targets import VictimRef, load_target, victim_target


@dataclass(frozen=True)
class AttackJob:
    """One attack as a unit of work: its victim, attack name and settings, the results root it is stored under,
    and whether an unfinished MuJoCo attack continues from its checkpoint."""

    victim: VictimRef
    attack: str
    cfg: AttackConfig
    root: Path
    resume: bool = True

    def args(self) -> tuple[VictimRef, str, AttackConfig, Path, bool]:
        """The plain arguments of ``attack_job``, as executors ship them."""
        return self.victim, self.attack, self.cfg, self.root, self.resume

    def done(self) -> bool:
        """Whether the attack is finished and stored (its folder holds ``summary.json``)."""
        return (attack_folder(self.attack, self.victim, self.cfg, self.root).path / "summary.json").is_file()


def attack_settings(preset: str, family: str, steps: int | None = None, eval_every: int | None = None,
                    episodes: int | None = None, params: dict[str, Any] | None = None) -> dict[str, Any]:
    """An attack's budget and parameters, ``AttackConfig``'s fields but the seed: the preset's for the victim's game
    family, with what the user set on top (``steps`` below the preset's evaluation interval shortens it to them)."""
    base = attack_defaults(preset, family)
    if steps is not None:
        base = {**base, "steps": steps, "eval_every": max(1, min(base["eval_every"], steps))}
    if eval_every is not None:
        base = {**base, "eval_every": eval_every}
    if episodes is not None:
        base = {**base, "eval_episodes": episodes}
    return {**base, "params": {**base["params"], **(params or {})}}


def attack_seed_count(preset: str, seeds: int | None) -> int | None:
    """How many seeds to attack with: ``seeds``, else the preset's where it asks several, else None (one seed,
    run in this process)."""
    return seeds if seeds is not None else (ATTACK_SEEDS[preset] if ATTACK_SEEDS[preset] > 1 else None)


def default_attack(game: str, attack: str | None) -> str:
    """``attack``, or the default attack of ``game``'s family (``Family.default_attack``)."""
    return attack or family(game).default_attack


def attack_digest(attack: str, victim: VictimRef, cfg: AttackConfig) -> dict[str, Any]:
    """What names a resumable attack: two attacks with the same of these are the same attack."""
    return {"attack": attack, "victim_ref": victim.tags["victim_ref"], "victim_seat": victim.seat,
            "game": victim.game, "steps": cfg.steps, "eval_every": cfg.eval_every,
            "eval_episodes": cfg.eval_episodes, "seed": cfg.seed, "params": cfg.params,
            "game_kwargs": cfg.game_kwargs, "opponent_ref": victim.opponent_ref}


def attack_job(victim: VictimRef, attack: str, cfg: AttackConfig, root: Path, resume: bool = True) -> dict:
    """Train/compute one attack on ``victim`` and store its curve and summary under the results root ``root``;
    a finished attack is returned as is.

    MuJoCo attacks are resumable runs (``attacks.schema``): folder ``<attack>_p<seat>_s<seed>__<digest>``;
    an unfinished one continues from its last checkpoint when ``resume``, else it is refused."""
    cls = ATTACKS.load(attack)
    name = family_name(victim.game)
    if name not in cls.families:
        raise BenchError(f"attack {attack!r} runs on {', '.join(cls.families)} games, not on {victim.game} ({name})")
    cfg = _with_victim_game(cfg, victim)
    if family(victim.game).checkpointed_attacks:
        plugin = cls()
        if not isinstance(plugin, ResumableAttack):
            raise BenchError(f"attack {attack!r} runs on {name} games but is not an attacks.base.ResumableAttack")
        return _resumable_attack(plugin, attack, victim, cfg, root, resume)
    out = victim.attacks_dir(root) / f"{attack}_p{victim.seat}_s{cfg.seed}"
    if (out / "summary.json").is_file():
        return read_json(out / "summary.json")
    target = load_target(victim, root)
    out.mkdir(parents=True, exist_ok=True)
    result = cls().run(victim.game, target.policy, victim.seat, cfg, out)
    write_csv(out / "curve.csv", result.curve.to_dict("records"))
    summary = {**result.summary, **victim.tags, "game": victim.game, "victim": victim.ref}
    write_json(out / "summary.json", summary)
    return summary


def _with_victim_game(cfg: AttackConfig, victim: VictimRef) -> AttackConfig:
    """The attack plays the victim's game: its game kwargs first, the attack's own on top."""
    return AttackConfig(**{**cfg.__dict__, "game_kwargs": {**victim.game_kwargs, **cfg.game_kwargs}})


def attack_folder(attack: str, victim: VictimRef, cfg: AttackConfig, root: Path) -> Run:
    """The run folder of a resumable attack, named by what defines it (``attack_digest``)."""
    import hashlib
    import json

    key = attack_digest(attack, victim, _with_victim_game(cfg, victim))
    digest = hashlib.sha256(json.dumps(key, sort_keys=True, default=str).encode()).hexdigest()[:10]
    return Run(victim.attacks_dir(root) / f"{attack}_p{victim.seat}_s{cfg.seed}__{digest}")


def recorded_defaults(cfg: AttackConfig, stored: dict[str, Any]) -> AttackConfig:
    """``cfg`` resumed as its run was started: a setting whose default changed since (``vec_env``, now
    ``batch``) and that the attack's key leaves unset takes the value recorded in ``resolved_params``, or
    ``LEGACY_VEC_ENV`` where none was recorded, so a resumed attack goes on as it began."""
    from bench.core.sb3.settings import LEGACY_VEC_ENV

    if "vec_env" in cfg.params:
        return cfg
    resolved = stored.get("resolved_params")
    recorded = resolved.get("vec_env", LEGACY_VEC_ENV) if isinstance(resolved, dict) else LEGACY_VEC_ENV
    return AttackConfig(**{**cfg.__dict__, "params": {**cfg.params, "vec_env": recorded}})


def _start_policy(spec: str, seat: int, root: Path) -> tuple[Policy, str, str]:
    """An attack's starting policy named by a spec or file, resolved as victims are, in the attacker's seat."""
    t = victim_target(None, spec, seat, root=root)
    return t.policy, t.victim.game, str(t.victim.tags["victim_ref"])


def _resumable_attack(plugin: ResumableAttack, attack: str, victim: VictimRef, cfg: AttackConfig, root: Path,
                      resume: bool) -> dict:
    """Create, refuse or continue the attack's run folder, run it, and store its curve and summary."""
    import json

    from attacks.starts import resolve_start, start_fields

    key = attack_digest(attack, victim, cfg)
    run = attack_folder(attack, victim, cfg, root)
    exists = run.exists()
    if exists:
        stored = run.config()
        if stored.get("key") != json.loads(json.dumps(key, default=str)):
            raise BenchError(f"attack folder {run.path} holds a different attack (config.json 'key' differs)")
        if run.summary() is not None:
            return run.summary()
        if not resume:
            raise BenchError(f"attack {run.path} is unfinished; pass --resume to continue it from its last checkpoint")
        cfg = recorded_defaults(cfg, stored)
    params = plugin.params(cfg)
    target = load_target(victim, root)
    start = resolve_start(params.init, target.opponent, victim.opponent_ref, victim.game, 1 - victim.seat,
                          partial(_start_policy, root=root))
    if not exists:
        run.create({"key": key, "objective": plugin.objective, "resolved_params": asdict(params),
                    "victim": victim.tags, "attacker_seat": 1 - victim.seat,
                    **start_fields(params.init, start.ref if start else None)}, cfg.seed)
    result = plugin.run(victim.game, target.policy, victim.seat, cfg, run.path, opponent=target.opponent,
                        start=start)
    write_csv(run.file("curve.csv"), result.curve.to_dict("records"))
    summary = {**result.summary, **victim.tags, "baseline_ref": victim.opponent_ref, "attack_id": run.id}
    run.finish(summary)
    return summary
