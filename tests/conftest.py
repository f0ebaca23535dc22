import os
import pathlib
import sys

import pytest
from hypothesis import settings
from hypothesis.database import DirectoryBasedExampleDatabase

# Qt renders without a display in tests.
os.environ.setdefault("QT_QPA_PLATFORM", "offscreen")
# No notice of numba compiling on stderr (meshcore._compile), in this process and the commands the
# tests run: what they print must not depend on whether numba's cache is warm. The tests of
# the notice ask for it.
os.environ["LEPPMESH_COMPILE_NOTICE"] = "0"
sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))

ROOT = pathlib.Path(__file__).resolve().parents[1]

# Every property-test failure reproducible: random examples (not derandomized), each failure's
# example kept in the repository's database (.hypothesis/, gitignored) whatever the working
# directory, so the next run tries it first, and printed with its reproduction blob; the
# seed of a failing test is added to its report (pytest_runtest_makereport below).
settings.register_profile(
    "leppmesh",
    derandomize=False,
    print_blob=True,
    database=DirectoryBasedExampleDatabase(str(ROOT / ".hypothesis" / "examples")),
)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "leppmesh"))


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_makereport(item, call):
    outcome = yield
    report = outcome.get_result()
    if report.when != "call" or not report.failed:
        return
    test = getattr(item, "obj", None)
    if not getattr(test, "is_hypothesis_test", False):
        return
    # Set by hypothesis for a run on a random seed (None under --hypothesis-seed or @seed).
    seed = getattr(test, "_hypothesis_internal_use_generated_seed", None)
    forced = item.config.getoption("hypothesis_seed", None)
    if seed is not None:
        text = (f"random seed {seed}: rerun with --hypothesis-seed={seed} or @seed({seed}); "
                f"the failing example is also in {ROOT / '.hypothesis'} and is tried first "
                "by the next run")
    elif forced is not None:
        text = f"run with --hypothesis-seed={forced}"
    else:
        return
    report.sections.append(("hypothesis seed", text))


APP_TESTS = ROOT / "tests" / "app"


@pytest.fixture(autouse=True)
def _automatic_cycle_collection_outside_the_app_tests(request):
    """The app's window switches Python's automatic cycle collector off for the process (it
    collects in the GUI thread instead, app.collect); the tests after the app's get it back.
    Within the app's tests it stays off: a worker thread left from an earlier test must not
    collect a Qt wrapper."""
    import gc

    if APP_TESTS not in pathlib.Path(str(request.node.fspath)).parents:
        gc.enable()
    yield
