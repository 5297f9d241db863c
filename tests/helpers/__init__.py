"""What the tests share, in one place (docs/testing.md, "Layout"): builders of scenes, F12 and reading
its files back, a fresh shader cache, the headless viewport, panels' labels, the cases the benchmarks
share, the GPU probes. Test modules import from here, never from one another
(tests/repository/test_layout.py checks it). On sys.path through tests/conftest.py (the benchmarks put
tests/ there themselves): `from helpers.scenes import cube`."""
