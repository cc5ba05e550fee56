"""The virtual robot read through ur_rtde's RTDEReceiveInterface, on its own loopback address
(ur_rtde always connects to port 30004)."""

import pytest

import faac

HOST = "127.0.0.21"


def test_virtual_robot_serves_ur_rtde():
    rtde_receive = pytest.importorskip(
        "rtde_receive", reason="the ur-rtde wheel (pip install ur-rtde) is not available for this Python"
    )
    with faac.VirtualRobot(host=HOST, port=30004, script_port=30002, dashboard_port=29999) as robot:
        assert robot.rtde_addr == (HOST, 30004)
        r = rtde_receive.RTDEReceiveInterface(HOST)
        try:
            pose = r.getActualTCPPose()
            assert len(pose) == 6
            assert pose == pytest.approx(robot.pose, abs=1e-3)
            assert r.getTimestamp() >= 0.0
        finally:
            r.disconnect()
    with pytest.raises(RuntimeError, match="closed"):
        robot.pose


def test_virtual_robot_refuses_remote_and_bad_values():
    with pytest.raises(ValueError, match="loopback"):
        faac.VirtualRobot(host="8.8.8.8")
    with pytest.raises(ValueError, match="model"):
        faac.VirtualRobot(host="127.0.0.22", model="ur99")
    with pytest.raises(ValueError, match="stiffness"):
        faac.VirtualRobot(host="127.0.0.22", stiffness=-1.0)
