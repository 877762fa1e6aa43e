"""The project's models against the numbers the papers published.

Run: python python/examples/03_compare_paper.py
"""

from softskin import paper

print("tables:", ", ".join(paper.names()))

t = paper.load("seed000_table2_interface_parallel")
print(f"\n{t.table}\n({t.seed}; {t.units})")
for row in t.rows()[:4]:
    print("  ", row)

print("\nquantity     case                     paper    model   model/paper")
for r in paper.compare():
    print(f"{r.quantity:12} {r.case:22} {r.paper:6.1f} {r.model:8.1f} {r.ratio:9.2f}   ({r.units})")
