"""Code generation: compiled C vs CasADi VM vs plain numpy, the on-disk cache, the VM fallback."""

import casadi as ca
import numpy as np
import pytest

import robots
from taskqp.control import PID, ClosedLoop, VelocityPI, compile_function, find_compiler
from taskqp.control.references import PoseSegment, pose_references
from taskqp.control.tuning import adaptive_law

#: parity required between the three implementations over a 3 s closed-loop run
PARITY_TOL = 1e-10
STEPS = 300

needs_compiler = pytest.mark.skipif(find_compiler() is None, reason="no C compiler on this machine")


@pytest.fixture(scope="module")
def cache(tmp_path_factory):
    return tmp_path_factory.mktemp("codegen-cache")


def references() -> np.ndarray:
    """Surge, heave and a yaw turn at once, so that every term of the model is exercised."""
    return pose_references([PoseSegment(STEPS * 0.01, position=(0.5, 0.2, 0.3), rpy=(0.1, -0.1, 0.6))], 0.01)


def configurations():
    heavy = robots.bluerov2_heavy()
    layout = robots.bluerov2_heavy_layout()
    full = adaptive_law(heavy)
    full_law = type(full)("full", K_s=full.K_s, K_theta=np.full(27, 50.0), lambda_p=1.0, lambda_o=1.0)
    return {
        "adaptive-full/yoerger": ClosedLoop(
            heavy, full_law, robots.ThrusterDynamics(layout, robots.t200(k1=0.9, k2=-0.5), k_inf_hat=2.2)
        ),
        "adaptive-3.18/ideal": ClosedLoop(heavy, adaptive_law(heavy), robots.IdealThrusters(layout, 12.0)),
        "pid/direct/girona": ClosedLoop(
            robots.girona500(), PID(K_P=50.0, K_I=5.0, K_D=80.0, integral_limit=3.0)
        ),
        "pi-3.47/rexrov": ClosedLoop(
            robots.rexrov(), VelocityPI(K_P=3000.0, K_I=300.0, integral_limit=500.0)
        ),
    }


CONFIGURATIONS = configurations()


@needs_compiler
@pytest.mark.parametrize("name", list(CONFIGURATIONS))
def test_compiled_vm_and_numpy_agree(name, cache):
    """The compiled library, the CasADi VM and the numpy implementation give the same run to 1e-10."""
    loop = CONFIGURATIONS[name]
    x0 = loop.initial_state(
        position=[0.1, -0.1, 0.0], rpy=[0.05, 0.0, -0.1], nu=[0.05, 0.0, 0.02, 0.0, 0.01, 0.0]
    )
    current = np.array([0.2, 0.2, 0.0])
    runs = {
        backend: loop.simulate(x0, references(), current, backend=backend, chunk=128, cache=cache)
        for backend in ("compiled", "vm", "numpy")
    }
    assert runs["compiled"].backend == "compiled" and runs["vm"].backend == "vm"
    scale = max(1.0, np.abs(runs["numpy"].y).max())
    for backend in ("compiled", "vm"):
        assert np.abs(runs[backend].x - runs["numpy"].x).max() < PARITY_TOL
        assert np.abs(runs[backend].y - runs["numpy"].y).max() < PARITY_TOL * scale
    assert np.abs(runs["numpy"].x[-1, :3] - x0[:3]).max() > 0.1  # it moved: not a trivial comparison


def test_thruster_dynamics_saturate_in_the_log():
    """A weak actuator set saturates and the log counts it (numpy path)."""
    heavy = robots.bluerov2_heavy()
    loop = ClosedLoop(heavy, adaptive_law(heavy), robots.IdealThrusters(robots.bluerov2_heavy_layout(), 1.0))
    traj = loop.simulate(loop.initial_state(), references()[:100], np.array([0.2, 0.2, 0.0]), backend="numpy")
    assert traj.saturated.max() >= 1


@needs_compiler
def test_cache_reuses_the_library_and_separates_expressions(cache):
    """The same expression compiles once (same file, untouched); a different one gets another file."""
    x = ca.SX.sym("x", 2)
    f = ca.Function("cache_probe", [x], [ca.sin(x) * 2.0])
    first = compile_function(f, cache=cache)
    mtime = first.library.stat().st_mtime_ns
    again = compile_function(f, cache=cache)
    assert again.library == first.library and again.library.stat().st_mtime_ns == mtime
    other = compile_function(ca.Function("cache_probe", [x], [ca.sin(x) * 3.0]), cache=cache)
    assert other.digest != first.digest and other.library != first.library
    assert np.allclose(np.asarray(other(np.array([0.3, 0.4]))).ravel(), 3.0 * np.sin([0.3, 0.4]))


def test_without_compiler_the_vm_runs_the_same_function(tmp_path, monkeypatch):
    """No compiler found: the VM evaluates the function; the answer is the same and nothing is cached."""
    monkeypatch.setenv("CC", "no-such-compiler-taskqp")
    x = ca.SX.sym("x", 3)
    f = ca.Function("vm_probe", [x], [ca.cumsum(x * x)])
    result = compile_function(f, cache=tmp_path)
    assert result.backend == "vm" and result.library is None
    assert np.allclose(np.asarray(result(np.array([1.0, 2.0, 3.0]))).ravel(), [1.0, 5.0, 14.0])
    assert not list(tmp_path.iterdir())


def test_a_failing_compiler_falls_back_to_the_vm(tmp_path):
    """A compiler that fails leaves the VM in charge (and says so in the backend)."""
    x = ca.SX.sym("x")
    result = compile_function(ca.Function("fail_probe", [x], [x + 1]), cache=tmp_path, compiler="/bin/false")
    assert result.backend == "vm"
    assert float(result(1.0)) == 2.0


def test_cache_dir_follows_the_environment(tmp_path, monkeypatch):
    """TASKQP_CACHE_DIR overrides the default cache location."""
    from taskqp.control import cache_dir

    monkeypatch.setenv("TASKQP_CACHE_DIR", str(tmp_path / "here"))
    assert cache_dir() == tmp_path / "here"
