import pytest

from granflow_wf import params, validation


@pytest.fixture
def run_collision(tmp_path):
    """Render and run one collision on an engine (LAMMPS by default); return its contact."""
    counter = iter(range(1000))

    def _run(engine_name="lammps", **settings):
        c = validation.collision_outcome(settings, engine_name, tmp_path / f"collision{next(counter)}")
        return params.Collision.parse(settings), c

    return _run
