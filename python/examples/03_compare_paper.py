"""The project's models against the numbers the papers published.

Run: python python/examples/03_compare_paper.py
"""

from softskin import paper

print("tables:", ", ".join(paper.names()))

t = paper.load("seed000_table2_interface_parallel")
print(f"\n{t.table}\n({t.seed}; {t.units})")
for row in t.rows()[:4]:
    print("  ", row)

print()
print(paper.table())
