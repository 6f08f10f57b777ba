"""The package itself: version, exports, status names."""

import os

import incline


def test_version_is_the_cmake_project_version():
    assert incline.__version__ == os.environ["INCLINE_VERSION"]


def test_ray_status_values_follow_the_cpp_enum():
    assert [s.name for s in incline.RayStatus] == [
        "HIT", "NO_HIT", "ORIGIN_OCCUPIED", "ORIGIN_OUTSIDE_MAP", "INVALID_RAY"]
    assert int(incline.RayStatus.HIT) == 0 and int(incline.RayStatus.INVALID_RAY) == 4


def test_backends_and_public_names():
    assert "octomap" in incline.backends()
    for name in incline.__all__:
        assert hasattr(incline, name), name


def test_errors_are_value_errors():
    assert issubclass(incline.MapError, ValueError)
    assert issubclass(incline.RunError, ValueError)
