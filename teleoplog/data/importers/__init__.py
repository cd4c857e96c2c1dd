"""Importers: other recordings into teleoplog's demonstration logs (docs/importers.md).

- :mod:`~teleoplog.data.importers.andydata`: the paper's public dataset (CSV), both ways;
- :mod:`~teleoplog.data.importers.xsens`: Xsens MVN segment poses (CSV);
- :mod:`~teleoplog.data.importers.rosbag`: ROS 1 and ROS 2 bags (JointState, TF).
"""
