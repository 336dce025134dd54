"""``python -m pipeline inspect FILE.mcap [...]``: a summary of raw episode files."""

from __future__ import annotations

import sys
from pathlib import Path

from pipeline.episodes import EpisodeFileError, read_episode


def summary(path: Path) -> str:
    from mcap.reader import make_reader

    ep = read_episode(path)
    with open(path, "rb") as f:
        stats = make_reader(f).get_summary()
    channels = sorted(
        (ch.topic, stats.statistics.channel_message_counts.get(cid, 0)) for cid, ch in stats.channels.items()
    )
    m = ep.meta
    lines = [
        f"{path}",
        f"  task         {m['task']}  ({m['instruction']!r})",
        f"  seed         {m['seed']}",
        f"  length       {len(ep)} steps",
        f"  success      {m['success']}" + (f" (at step {m['success_step']})" if m.get("success_step") is not None else ""),
        f"  source       {m.get('source', '?')}  expert {m.get('expert', {})}",
        f"  model.xml    {len(ep.model_xml)} bytes",
        "  channels",
    ]
    lines += [f"    {topic:<16} {count} messages" for topic, count in channels]
    return "\n".join(lines)


def main(paths: list[str]) -> int:
    if not paths:
        print("usage: python -m pipeline inspect FILE.mcap [FILE.mcap ...]", file=sys.stderr)
        return 2
    status = 0
    for p in paths:
        try:
            print(summary(Path(p)))
        except FileNotFoundError:
            print(f"error: {p}: no such file", file=sys.stderr)
            status = 2
        except EpisodeFileError as exc:
            print(f"error: {exc}", file=sys.stderr)
            status = 2
    return status
