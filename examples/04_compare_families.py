"""Every profile family on the same move, nominal and under the plant's variations.

Run: python examples/04_compare_families.py   (about 10 s; writes out/04_compare.png)
"""

from pathlib import Path

from flexshape.plants.loading import default_plant
from flexshape.study.compare import compare_families

comp = compare_families(default_plant(), a_max_values=(30.0, 60.0))  # the thesis bases' rho is searched here without a store
for r in comp.results:
    print(
        f"{r.family:22s} a_max {r.a_max:4g}  total {r.total_move_time:7.4f} s  worst case {r.worst_case_total_move_time:7.4f} s ({r.worst_case_variation})"
    )
for v in comp.verdicts():
    print(
        f"a_max {v['a_max']:g}: thesis best {v['thesis_family']} {v['thesis_total_move_time']:.4f} s; "
        f"fastest {v['fastest_family']} {v['fastest_total_move_time']:.4f} s; best as robust {v['best_family']} ({v['gain']:+.1%})"
    )
Path("out").mkdir(exist_ok=True)
comp.plot(Path("out") / "04_compare.png")
