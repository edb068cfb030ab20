"""On a real robot: camera frames -> safety map (reviewed once) -> filter at control rate.

Run ``semsafe render src/semsafe/sim/scenes/laptop_books_cup_of_water.yaml -o frames`` and
``semsafe perceive frames --held "cup of water" -o safety_map`` first (or use your own frames).
"""

import numpy as np

from semsafe.control.certifier.map_filter import filter_from_map
from semsafe.robots.fr3 import fr3_spec
from semsafe.world.safety_map import load_safety_map

safety_map = load_safety_map("safety_map")  # the folder semsafe perceive wrote
robot = fr3_spec()
safety_filter = filter_from_map(safety_map, robot, mode="semantic", rate_hz=45.0)
q = robot.q_home.copy()  # read from the robot in the loop
u_cmd = np.array([0.0, 0.3, 0.0, 0.2, 0.0, 0.0, 0.0])  # a teleoperation or policy command [rad/s]
result = safety_filter.step(q, u_cmd)  # never raises; u = 0 and a status on any fault
print(result.status, np.round(result.u_cert, 3), result.active[:3])
