"""fly() returns the flight's summary and samples; benchmark() runs a problem file and returns its logs."""
import numpy as np

import ompl_mav


def test_fly_summary_and_samples(forest):
    summary, samples = ompl_mav.fly(forest, goal=[-9.0, 0.5, 1.0], max_time=40.0,
                                    faults={"odometry_noise": 0.01})
    assert summary["world"] == "forest" and summary["goal"] == [-9, 0.5, 1]
    assert summary["reached"] and summary["collisions"] == 0, summary
    n = len(samples["t"])
    assert n > 10 and np.all(np.diff(samples["t"]) > 0)
    for key in ("position", "velocity", "desired"):
        assert samples[key].shape == (n, 3)
    for key in ("clearance", "desired_clearance", "map_clearance", "yaw"):
        assert samples[key].shape == (n,)
    assert len(samples["state"]) == n and set(samples["state"]) <= {"Wait", "Gen", "Exec"}
    np.testing.assert_allclose(samples["position"][0], forest.start, atol=0.05)
    assert np.linalg.norm(samples["position"][-1] - [-9.0, 0.5, 1.0]) < 0.5
    assert samples["clearance"].min() >= summary["min_clearance"] - 1e-3


def test_benchmark_writes_a_log(tmp_path):
    problem = tmp_path / "tiny.cfg"
    problem.write_text("[problem]\nname = tiny\nworld = forest\nseed = 1\nresolution = 0.2\n"
                       "[benchmark]\ntime_limit = 0.2\nrun_count = 2\noutput = out\n"
                       "[planner]\nadaptiverrtstar =\n")
    logs = ompl_mav.benchmark(str(problem))
    assert len(logs) == 1 and logs[0].endswith(".log")
    text = open(logs[0]).read()
    assert "AdaptiveRRTstar" in text and "2 runs" in text
