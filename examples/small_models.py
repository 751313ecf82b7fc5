"""The paper's reduced models: the three-film vertex, the four-bubble swirl, and a spring network.

- Three films meeting at one mobile vertex, a pressure step in one bubble then reversed: equal
  films retrace a straight path, unequal films (disorder) enclose a loop (the paper's Fig. 3).
- Four bubbles, one driven by a sine cycle: the two central vertices swirl clockwise or
  counter-clockwise, cooperating or competing (Fig. 5g,h).
- A linear spring network (no volume constraint) driven the same way, for comparison.

Run: python examples/small_models.py [OUTPUT_DIR]
"""

import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

from solvers.models.four_bubble import four_bubble
from solvers.models.springs import spring_network
from solvers.models.three_film import three_film

out = Path(sys.argv[1] if len(sys.argv) > 1 else "example_output")
out.mkdir(parents=True, exist_ok=True)

fig, ax = plt.subplots(figsize=(4, 4))
for lengths, label in (((3e-3, 3e-3, 3e-3), "equal films"), ((2e-3, 3e-3, 4.5e-3), "disordered")):
    res = three_film(lengths, return_path=True)
    path = res["path"]
    print(f"three-film, {label}: enclosed area {res['enclosed_area']:.3e} m^2")
    ax.plot(path[:, 1] * 1e6, path[:, 2] * 1e6, label=label)
ax.set_xlabel("x (um)")
ax.set_ylabel("y (um)")
ax.set_aspect("equal", adjustable="datalim")
ax.legend()
fig.savefig(out / "three_film_paths.png", dpi=120, bbox_inches="tight")
print(f"wrote {out / 'three_film_paths.png'}")

for ratio in (1.0, 1.3):
    res = four_bubble(ratio=ratio, period=10.0, samples=100)
    print(f"four-bubble, gas ratio {ratio}: " + ", ".join(f"{k} = {v:.3g}" for k, v in res.items()
                                                        if isinstance(v, float)))  # fmt: skip

res = spring_network(60, seed=1, samples=100)
print("spring network: " + ", ".join(f"{k} = {v:.3g}" for k, v in res.items()))
