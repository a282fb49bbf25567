"""The README's road-holding table and paragraph, from the committed full report.

``python docs/readme_random_roads.py [REPORT_JSON]`` prints them from
``reports/report.json`` (default; the full report's ``random_roads`` study, 200
seeds per cell) or from the ``report.json`` of a ``halfcar random-roads`` run;
``tests/test_study_random_roads.py`` checks that the README holds them.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from verification.study_random_roads import readme_random_roads_text  # noqa: E402


def main(argv=None):
    argv = sys.argv[1:] if argv is None else argv
    path = Path(argv[0]) if argv else ROOT / "reports" / "report.json"
    print(readme_random_roads_text(json.loads(path.read_text())))
    return 0


if __name__ == "__main__":
    sys.exit(main())
