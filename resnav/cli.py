"""The ``resnav`` command line: ``resnav <group> <command> [options]``."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from pathlib import Path


def _bench_sim(args: argparse.Namespace) -> int:
    from resnav.bench.sim_throughput import main as bench_sim_main

    return bench_sim_main(envs=args.envs, threads=args.threads, steps=args.steps, as_json=args.json)


def _bench_latency(args: argparse.Namespace) -> int:
    from resnav.deploy.latency import main as bench_latency_main

    return bench_latency_main(setting=args.setting, calls=args.calls, as_json=args.json)


def _export(args: argparse.Namespace) -> int:
    from resnav.deploy.export import main as export_main

    return export_main(args.setting, args.out, args.checkpoint, args.loco_policy, args.steps)


def _terrain_preview(args: argparse.Namespace) -> int:
    from resnav.terrain.pictures import preview_png

    preview_png(Path(args.out), seed=args.seed)
    return 0


def _terrain_sample(args: argparse.Namespace) -> int:
    from resnav.terrain.pictures import sample_png

    sample_png(Path(args.out), seed=args.seed)
    return 0


def _train(args: argparse.Namespace) -> int:
    from resnav.rl.train import train

    train(
        args.task,
        args.preset,
        run_dir=args.run_dir,
        resume=args.resume,
        iterations=args.iterations,
        seed=args.seed,
        loco_policy=args.loco_policy,
    )
    return 0


def _eval_loco(args: argparse.Namespace) -> int:
    from resnav.eval.loco import main as eval_loco_main

    if args.rim_command != "random" and not args.rim_starts:
        raise SystemExit("--rim-command: only with --rim-starts")
    return eval_loco_main(
        args.checkpoint,
        args.envs,
        args.seed,
        args.level,
        args.json,
        args.rim_starts,
        args.rim_command,
        args.walk_ins,
        args.back_out,
        args.climb_outs,
        args.creep,
    )


def _eval_nav(args: argparse.Namespace) -> int:
    from resnav.eval.nav import main as eval_nav_main

    return eval_nav_main(
        settings=args.settings,
        seeds=args.seeds,
        seeds_for=args.seeds_for,
        robots=args.robots,
        as_json=args.json,
        envs=args.test_envs,
        episode_s=args.episode_s,
        velocity_limit=args.velocity_limit,
        lane_walls=args.lane_walls,
        mirror=args.mirror_courses,
        out=args.out,
        checkpoints=args.checkpoints,
        allow_untrained=args.allow_untrained,
        loco_policy=args.loco_policy,
        speed_floor=args.speed_floor,
    )


def _eval_select(args: argparse.Namespace) -> int:
    from resnav.eval.select import main as select_main

    return select_main(
        args.run_dir,
        args.setting,
        args.seed,
        args.envs,
        args.robots,
        args.course_seed,
        args.first,
        args.every,
        args.out,
        args.loco_policy,
        args.episode_s,
        args.last,
        args.both_sides,
        args.speed_floor,
    )


def _demo(args: argparse.Namespace) -> int:
    from resnav.eval.demo import main as demo_main

    return demo_main(
        robots=args.robots,
        allow_untrained=args.allow_untrained,
        checkpoints=args.checkpoints,
        loco_policy=args.loco_policy,
        episode_s=args.episode_s,
        video=not args.no_video,
        out=args.out,
    )


def _add_nav_eval_options(parser: argparse.ArgumentParser) -> None:
    """Options shared by ``resnav eval`` and ``resnav demo``."""
    parser.add_argument("--checkpoints", type=Path, default=None, help="default: checkpoints/navigation")
    parser.add_argument(
        "--allow-untrained", action="store_true", help="use an untrained actor where a checkpoint is missing"
    )
    parser.add_argument("--loco-policy", default=None, help="TorchScript locomotion policy (default: shipped)")


def _play_loco(args: argparse.Namespace) -> int:
    from resnav.eval.play import main as play_main

    return play_main(args.video, args.checkpoint, args.seconds, args.seed, args.level)


def _ship_loco(args: argparse.Namespace) -> int:
    from resnav.rl.ship import ship_locomotion

    out = ship_locomotion(args.run_dir, args.out, args.checkpoint)
    print(f"shipped {out}")
    return 0


def _ship_nav(args: argparse.Namespace) -> int:
    from resnav.eval.settings import run_dir
    from resnav.rl.ship import ship_navigation

    out = ship_navigation(args.run_dir, args.out or run_dir(args.setting, args.seed), args.checkpoint)
    print(f"shipped {out}")
    return 0


def _average(args: argparse.Namespace) -> int:
    from resnav.rl.averaging import average_run

    try:
        target = average_run(args.run_dir, args.out, args.first, args.last, args.every)
    except (FileExistsError, FileNotFoundError, ValueError) as e:
        raise SystemExit(f"resnav average: {e}") from None
    print(f"wrote {target}")
    return 0


def _command(group: argparse._SubParsersAction, name: str, help: str, **kwargs) -> argparse.ArgumentParser:
    """A subcommand whose own ``--help`` opens with the line its group lists for it."""
    kwargs.setdefault("description", help)
    return group.add_parser(name, help=help, **kwargs)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="resnav", description="Resilient legged local navigation.")
    groups = parser.add_subparsers(dest="group", required=True)

    bench = _command(groups, "bench", help="throughput and latency benchmarks").add_subparsers(
        dest="command", required=True
    )
    sim = _command(bench, "sim", help="batched physics throughput: raw MuJoCo rollout vs the backend")
    sim.add_argument("--envs", type=int, default=256, help="robots stepped in one batch")
    sim.add_argument("--threads", type=int, default=None, help="default: one per CPU core")
    sim.add_argument("--steps", type=int, default=50, help="policy steps (4 physics substeps each) to time")
    sim.add_argument("--json", action="store_true", help="print one JSON object")
    sim.set_defaults(func=_bench_sim)
    latency = _command(bench, "latency", help="batch-1 navigation policy latency on 1 CPU thread (torch, ONNX)")
    latency.add_argument("--setting", default="ours", help="nav preset whose architecture is timed")
    latency.add_argument("--calls", type=int, default=1000, help="timed calls after warm-up")
    latency.add_argument("--json", action="store_true", help="print one JSON object")
    latency.set_defaults(func=_bench_latency)

    export = _command(groups, "export", help="export a navigation policy to ONNX (checked in onnxruntime)")
    export.add_argument("--setting", default="ours", help="nav preset: ours, oracle, nopro, noext, nomem, noreg")
    export.add_argument("--out", type=Path, required=True, help="output .onnx (never overwritten)")
    export.add_argument(
        "--checkpoint",
        type=Path,
        default=None,
        help="model_<it>.pt or run dir (default: checkpoints/navigation/<setting>/seed_0/)",
    )
    export.add_argument("--loco-policy", type=Path, default=None, help="locomotion TorchScript for the check rollout")
    export.add_argument("--steps", type=int, default=200, help="navigation steps of the torch/ONNX check rollout")
    export.set_defaults(func=_export)

    train = _command(groups, "train", help="train a policy with PPO (rsl-rl-lib)")
    train.add_argument("task", choices=["loco", "nav"], help="loco: the locomotion policy; nav: a navigation setting")
    train.add_argument("--preset", "--setting", dest="preset", default="rough", help="preset (nav: the setting)")
    train.add_argument("--resume", action="store_true", help="continue from the run's latest checkpoint")
    train.add_argument("--run-dir", type=Path, default=None, help="default: logs/<task>_<preset>[_seed<K>]")
    train.add_argument("--iterations", type=int, default=None, help="total iterations (default: the preset's)")
    train.add_argument("--seed", type=int, default=None, help="training seed (default: the preset's)")
    train.add_argument(
        "--loco-policy", type=Path, default=None, help="nav: frozen locomotion TorchScript (default: shipped)"
    )
    train.set_defaults(func=_train)

    evaluate_parser = _command(
        groups,
        "eval",
        help="evaluate policies: without a subcommand, the navigation evaluation (Table I)",
        description="Navigation evaluation: every setting x seed x test environment into results/<timestamp>/. "
        "`resnav eval loco` evaluates the locomotion policy instead.",
    )
    evaluate_parser.add_argument("--settings", default="ours,oracle,planner", help="comma-separated settings")
    evaluate_parser.add_argument("--seeds", default="0,1,2", help="training seeds (the Planner: evaluation seeds)")
    evaluate_parser.add_argument(
        "--seeds-for",
        action="append",
        default=None,
        metavar="SETTING=SEEDS",
        help="other seeds for one setting, e.g. oracle=0,1 beside --seeds 0,1,2 (repeatable)",
    )
    evaluate_parser.add_argument(
        "--robots",
        type=int,
        default=100,
        help="robots per run; robot n runs lane n %% 100 with its own draw of the hidden features",
    )
    evaluate_parser.add_argument(
        "--envs", dest="test_envs", default=None, help="test environments, e.g. Obstacles-50,Pits-0 (default: all six)"
    )
    evaluate_parser.add_argument("--episode-s", type=float, default=18.0, help="episode length [s]")
    evaluate_parser.add_argument(
        "--velocity-limit",
        type=float,
        default=1.0,
        help="the speed limit v_bar every robot is given [m/s] (training samples 0.5-1.0)",
    )
    evaluate_parser.add_argument(
        "--speed-floor",
        type=float,
        default=None,
        help="raise planar commands from 0.2 m/s up to this speed to it [m/s] (default: the setting's, 0: off), "
        "for a locomotion policy that barely moves on slow commands",
    )
    evaluate_parser.add_argument(
        "--lane-walls",
        type=float,
        default=0.0,
        help="walls this high [m] along every lane boundary, seen by every navigator (default 0: none), "
        "closing the free strip beside the features",
    )
    evaluate_parser.add_argument(
        "--mirror-courses",
        action="store_true",
        help="reflect every lane across its centre line, so that the features staggered to +y lie at -y "
        "and back (same draws otherwise): measures how much a route habit of one side decides the score",
    )
    evaluate_parser.add_argument("--out", type=Path, default=None, help="output folder (default: results/<timestamp>)")
    evaluate_parser.add_argument("--json", action="store_true", help="print one JSON object")
    _add_nav_eval_options(evaluate_parser)
    evaluate_parser.set_defaults(func=_eval_nav)
    evaluate = evaluate_parser.add_subparsers(dest="command", required=False)
    eval_loco = _command(evaluate, "loco", help="velocity tracking of the locomotion policy")
    eval_loco.add_argument("--checkpoint", type=Path, default=None, help="TorchScript policy (default: shipped)")
    eval_loco.add_argument("--envs", type=int, default=256, help="robots")
    eval_loco.add_argument("--seed", type=int, default=0, help="seed of the commands and the terrain")
    eval_loco.add_argument("--level", type=int, default=None, help="terrain row 0-9 (default 5; rim starts 6)")
    eval_loco.add_argument(
        "--rim-starts", action="store_true", help="recovery from the rim of an unseen pit instead of tracking"
    )
    eval_loco.add_argument(
        "--rim-command",
        choices=("random", "away", "toward"),
        default="random",
        help="rim starts: command direction (away from / toward the pit, or random)",
    )
    eval_loco.add_argument(
        "--walk-ins", action="store_true", help="walking into an unseen pit (misstep, fall rates) instead of tracking"
    )
    eval_loco.add_argument(
        "--back-out", action="store_true", help="walk-ins: after 2.5 s toward the pit, back away from it for 3 s"
    )
    eval_loco.add_argument(
        "--climb-outs",
        action="store_true",
        help="backing out of an unseen pit from the front feet already over it (fall, stuck, out-of-pit rates)",
    )
    eval_loco.add_argument(
        "--creep",
        action="store_true",
        help="speed reached for slow commands (0.2-0.4 m/s) held on level ground",
    )
    eval_loco.add_argument("--json", action="store_true", help="print one JSON object")
    eval_loco.set_defaults(func=_eval_loco)
    select = _command(
        evaluate, "select", help="evaluate a run's checkpoints on held-out validation courses and pick the best"
    )
    select.add_argument("--run-dir", type=Path, required=True, help="training run with model_<it>.pt files")
    select.add_argument("--setting", default="ours", help="the run's nav setting")
    select.add_argument("--seed", type=int, default=0, help="the run's training seed (draws visibility and noise)")
    select.add_argument("--envs", default="Obstacles-50,Pits-50", help="validation environments")
    select.add_argument("--robots", type=int, default=50, help="robots per run")
    select.add_argument("--course-seed", type=int, default=1, help="course layout seed (0, the test courses, refused)")
    select.add_argument("--first", type=int, default=0, help="skip checkpoints before this iteration")
    select.add_argument("--last", type=int, default=None, help="skip checkpoints after this iteration")
    select.add_argument("--every", type=int, default=1, help="evaluate every k-th saved checkpoint")
    select.add_argument("--out", type=Path, default=None, help="output folder (default: results/select_<timestamp>)")
    select.add_argument("--episode-s", type=float, default=18.0, help="episode length [s]")
    select.add_argument("--loco-policy", default=None, help="TorchScript locomotion policy (default: the run's)")
    select.add_argument(
        "--speed-floor", type=float, default=None, help="as `resnav eval --speed-floor` (default: the setting's)"
    )
    select.add_argument(
        "--both-sides",
        action="store_true",
        help="also run each environment on its mirrored course; the pick weighs both sides",
    )
    select.set_defaults(func=_eval_select)

    play = _command(groups, "play", help="render a policy to video").add_subparsers(dest="command", required=True)
    play_loco = _command(play, "loco", help="the locomotion policy walking on rough terrain")
    play_loco.add_argument("--video", type=Path, required=True, help="output .mp4")
    play_loco.add_argument("--checkpoint", type=Path, default=None, help="TorchScript policy (default: shipped)")
    play_loco.add_argument("--seconds", type=float, default=12.0, help="length of the video [s]")
    play_loco.add_argument("--seed", type=int, default=0, help="seed of the commands and the terrain")
    play_loco.add_argument("--level", type=int, default=5, help="terrain row 0-9")
    play_loco.set_defaults(func=_play_loco)

    demo = _command(groups, "demo", help="Ours against the Planner at 0 %% visibility: table, PNG and MP4")
    demo.add_argument("--robots", type=int, default=10, help="robots per course (one per lane)")
    demo.add_argument("--episode-s", type=float, default=18.0, help="episode length [s]")
    demo.add_argument("--no-video", action="store_true", help="skip the MP4")
    demo.add_argument("--out", type=Path, default=None, help="output folder (default: output/demo_<timestamp>)")
    _add_nav_eval_options(demo)
    demo.set_defaults(func=_demo)

    ship = _command(groups, "ship", help="export a training run as a shipped checkpoint").add_subparsers(
        dest="command", required=True
    )
    ship_loco = _command(ship, "loco", help="write checkpoints/locomotion/ from a locomotion run")
    ship_loco.add_argument("--run-dir", type=Path, default=Path("logs/loco_rough"), help="locomotion training run")
    ship_loco.add_argument("--checkpoint", type=Path, default=None, help="default: the run's latest")
    ship_loco.add_argument("--out", type=Path, default=Path("checkpoints/locomotion"), help="output folder")
    ship_loco.set_defaults(func=_ship_loco)
    ship_nav = _command(ship, "nav", help="copy a navigation run into checkpoints/navigation/<setting>/seed_<k>/")
    ship_nav.add_argument("--run-dir", type=Path, required=True, help="e.g. logs/nav_ours_seed0")
    ship_nav.add_argument("--setting", required=True, help="the run's nav setting")
    ship_nav.add_argument("--seed", type=int, required=True, help="the run's training seed")
    ship_nav.add_argument("--checkpoint", type=Path, default=None, help="default: the run's latest")
    ship_nav.add_argument("--out", type=Path, default=None, help="default: checkpoints/navigation/<setting>/seed_<k>")
    ship_nav.set_defaults(func=_ship_nav)

    average = _command(groups, "average", help="average a navigation run's checkpoints into one (a model soup)")
    average.add_argument("--run-dir", type=Path, required=True, help="e.g. logs/nav_ours_seed0")
    average.add_argument("--first", type=int, required=True, help="first iteration of the window")
    average.add_argument("--last", type=int, default=None, help="last iteration of the window (default: the latest)")
    average.add_argument("--every", type=int, default=1, help="take every k-th saved checkpoint of the window")
    average.add_argument("--out", type=Path, required=True, help="a fresh folder; select and ship take it as a run")
    average.set_defaults(func=_average)

    terrain = _command(groups, "terrain", help="terrain pictures").add_subparsers(dest="command", required=True)
    preview = _command(terrain, "preview", help="PNG of the training terrain and the test courses")
    preview.add_argument("--out", required=True, help="output .png")
    preview.add_argument("--seed", type=int, default=0, help="terrain seed")
    preview.set_defaults(func=_terrain_preview)
    sample = _command(terrain, "sample", help="PNG of the true and perceived maps and the scan for one pose")
    sample.add_argument("--out", required=True, help="output .png")
    sample.add_argument("--seed", type=int, default=0, help="terrain and pose seed")
    sample.set_defaults(func=_terrain_sample)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    return int(args.func(args) or 0)


if __name__ == "__main__":
    sys.exit(main())
