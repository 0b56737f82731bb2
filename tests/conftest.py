import pytest

from granflow_wf import engine, params, render
from granflow_wf.analysis import collision


@pytest.fixture
def run_collision(tmp_path):
    """Render and run one collision on an engine (LAMMPS by default); return its contact."""
    counter = iter(range(1000))

    def _run(engine_name="lammps", **settings):
        p = params.Collision.parse(settings)
        out = render.render(p, tmp_path / f"collision{next(counter)}")
        engine.run(out, screen=False, engine=engine_name)
        d2 = p.d_w if p.target == "wall" else 1.0
        return p, collision.contact(collision.read(out), (1.0 + d2) / 2, g=p.g)

    return _run
