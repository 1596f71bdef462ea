"""``python -m ringbuckle.pipeline timing [ROOT]``: per-rule job time of a build."""

import sys

from .logs import timing

if __name__ == "__main__":  # pragma: no cover
    if len(sys.argv) >= 2 and sys.argv[1] == "timing":
        table = timing(sys.argv[2] if len(sys.argv) > 2 else ".")
        print(table.to_string(index=False, float_format=lambda v: f"{v:.1f}"))
        print(f"total job time {table['total_s'].sum():.1f} s")
    else:
        print("usage: python -m ringbuckle.pipeline timing [ROOT]", file=sys.stderr)
        sys.exit(2)
