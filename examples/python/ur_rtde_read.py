"""Read the virtual robot through ur_rtde (pip install ur-rtde), on its own loopback address.

    python examples/python/ur_rtde_read.py [127.0.0.21]
"""

import sys
import time

import faac

try:
    import rtde_receive
except ImportError:
    sys.exit("this example needs ur_rtde: pip install ur-rtde")

host = sys.argv[1] if len(sys.argv) > 1 else "127.0.0.21"
with faac.VirtualRobot(host=host) as robot:
    print(f"virtual robot: rtde {robot.rtde_addr}, script {robot.script_addr}, dashboard {robot.dashboard_addr}")
    r = rtde_receive.RTDEReceiveInterface(host)
    for _ in range(3):
        print(f"  t = {r.getTimestamp():8.3f} s  TCP pose {[round(v, 4) for v in r.getActualTCPPose()]}"
              f"  TCP force {[round(v, 3) for v in r.getActualTCPForce()]}")
        time.sleep(0.1)
    r.disconnect()
print("closed")
