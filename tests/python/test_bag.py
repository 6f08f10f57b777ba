"""incline.Bag: ROS 2 bags from Python, on the shared real bags (skipped
when absent) and on files that are not bags."""
import os
import pathlib

import numpy as np
import pytest

import incline

BAGS = pathlib.Path(os.environ.get("INCLINE_SHARED_DATA_DIR", "")) / "bags"


def shared_bag(name):
    path = BAGS / name
    if not path.exists():
        pytest.skip(f"shared data absent: {path}")
    return path


def test_the_neato_bag_lists_its_topics_with_their_metadata_counts():
    bag = incline.Bag(shared_bag("danpark13_neato_obstacle_avoider"))
    assert bag.storage == "sqlite3"
    topics = {t["name"]: t for t in bag.topics}
    assert topics["/scan"]["type"] == "sensor_msgs/msg/LaserScan"
    assert topics["/scan"]["count"] == 153
    assert all(t["count"] == t["metadata_count"] for t in bag.topics)
    info = bag.info()
    frames = {f["frame"]: f for f in info["frames"]}
    assert frames["base_laser_link"]["parent"] == "base_link"
    assert frames["base_footprint"]["parent"] == "odom" and not frames["base_footprint"]["static"]
    assert info["messages"] == 1545
    assert 32.0 < info["duration_s"] < 33.0


def test_a_bag_becomes_a_run_with_its_scans_in_memory():
    bag = incline.Bag(shared_bag("danpark13_neato_obstacle_avoider"))
    run = bag.to_run(sources={"scan": "/scan"})
    assert len(run) == 153
    odometry = run.odometry
    assert odometry.shape == (166, 8)
    assert odometry[0, 0] == 0.0
    steps = np.linalg.norm(np.diff(odometry[:, 1:3], axis=0), axis=1)
    assert steps.max() < 0.5
    with pytest.raises(incline.BagError, match="source 'front' reads topic /front"):
        bag.to_run(sources={"front": "/front"})


def test_the_mcap_bag_reads_its_imu_topic():
    bag = incline.Bag(shared_bag("abitobot_imu_jointstates_mcap"))
    assert bag.storage == "mcap"
    counts = {t["name"]: t["count"] for t in bag.topics}
    assert counts == {"/imu/data": 4712, "/joint_states": 1866}


def test_what_is_not_a_bag_is_an_error_naming_it(tmp_path):
    (tmp_path / "x.mcap").write_bytes(b"\x89MCAP0\r\n" + b"\0" * 10)
    with pytest.raises(incline.BagError, match="x.mcap"):
        incline.Bag(tmp_path / "x.mcap")
    with pytest.raises(incline.BagError, match="no metadata.yaml"):
        incline.Bag(tmp_path)
    assert issubclass(incline.BagError, ValueError)
