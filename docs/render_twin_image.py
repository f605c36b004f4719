"""Render the README's picture of the physics twin: a scripted warehouse-a episode at one moment.

Usage: python docs/render_twin_image.py [--tick T] [--seed S] [--out docs/images/warehouse-a-twin.png]

Runs the scripted team policy on ``twin.make("warehouse-a", fidelity="physics")``
and saves the overhead camera's view (:mod:`twin.viz.video`, with shadows) at
the end of tick T.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from PIL import Image

import twin
from twin.domains.warehouse import scripted_policy
from twin.viz.video import FrameRenderer


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--tick", type=int, default=12)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--width", type=int, default=800)
    parser.add_argument("--height", type=int, default=450)
    parser.add_argument("--out", type=Path, default=Path(__file__).parent / "images" / "warehouse-a-twin.png")
    args = parser.parse_args()
    env = twin.make("warehouse-a", fidelity="physics", horizon=args.tick)
    policy = scripted_policy(env.domain)
    decision = env.reset_decision(args.seed)
    while not decision.done:
        decision = env.step_decision(policy.act(decision))
    arena = env.domain.arena
    renderer = FrameRenderer(arena.model, arena.data, args.width, args.height, shadows=True)
    frame = renderer.render()
    renderer.close()
    args.out.parent.mkdir(parents=True, exist_ok=True)
    Image.fromarray(frame).quantize(colors=256, method=Image.Quantize.MEDIANCUT).save(args.out, optimize=True)
    print(f"tick {decision.t}, return {env.engine.episode_return:.1f}: {args.out} ({args.out.stat().st_size / 1000:.0f} kB)")


if __name__ == "__main__":
    main()
