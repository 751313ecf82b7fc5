"""The statistical edge-length model: the paper's Fig. 6a-e for one foam, then a Dask sweep.

Run: ``python examples/sweep_edge_model.py [OUTDIR]``. Writes ``edge_model_fig6.png`` (network
coloured by susceptibility, cumulative flips, length histograms, coupling matrix, flips per
cycle) and the sweep of ``sweep_edge_model.toml`` (table and figure) into OUTDIR. The same
sweep runs from the shell as ``foam sweep examples/sweep_edge_model.toml``.
"""

import math
import sys
from pathlib import Path

import foammesh as fm
from solvers.models.edge_model import EdgeLengthModel
from solvers.models.edge_model_figures import figure_6
from solvers.sweeps.cli import run_spec


def main(out: Path) -> None:
    out.mkdir(parents=True, exist_ok=True)
    mesh = fm.voronoi_foam(400, seeds="einstein", disorder=0.3, seed=2)
    model = EdgeLengthModel.from_mesh(mesh)  # injection at the central bubble
    result = model.run(10)  # default drive: 4 bubble areas in and out, 100 steps a cycle
    bound = (model.a0 / math.pi) ** 0.5
    print(f"{model.n_edges} edges, sum chi = {model.chi.sum():.4f} (sqrt(A0/pi) = {bound:.4f})")
    print("irreversible flips per cycle:", result.irreversible_per_cycle.tolist())
    print("reversible flips per cycle:  ", result.reversible_per_cycle.tolist())
    print("figure:", figure_6(model, result, out / "edge_model_fig6.png"))
    spec = Path(__file__).with_name("sweep_edge_model.toml")
    run_spec(spec, out=out / "sweep_edge_model.csv", progress=False)


if __name__ == "__main__":
    main(Path(sys.argv[1]) if len(sys.argv) > 1 else Path("."))
