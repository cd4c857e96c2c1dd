"""Topic names of teleoplog logs (see docs/log-format.md for types, stamps and units).

A "named vector" is a sensor_msgs/JointState: the channel names in ``name``, the values in
``position``, ``frame_id`` world (a teleoplog_msgs/ReferenceVector in earlier logs).
"""

OPERATOR_REFERENCE = "/operator/reference"
"""Named vector. The ideal (non-delayed) retargeted operator stream; stamp = operator
clock at which the sample was produced (its send time)."""

OPERATOR_SEGMENTS = "/operator/segments"
"""TFMessage. Human motion-capture segment poses (Xsens import), stamp = capture time."""

ROBOT_JOINT_STATES = "/robot/joint_states"
"""JointState. The robot's joint positions (IK output, or a recorded/simulated robot)."""

RECEIVED_PACKETS = "/robot/received"
"""Packet. Every operator packet as the robot received it: seq, send and receive stamps."""

PREDICTOR_STATE = "/predictor/state"
"""PredictorState. Mode, task and distances, alpha, beta, tau_f, tau_b at each tick."""

PREDICTOR_DELAYED = "/predictor/delayed"
"""Named vector. The latest received observation y(t - tau_f) at each tick."""

PREDICTOR_PREDICTED = "/predictor/predicted"
"""Named vector. The raw prediction y_hat(t + tau_b) before blending (S26)."""

CONTROLLER_REFERENCE = "/controller/reference"
"""Named vector. The blended reference sent to the controller (S27/S29)."""

ROBOT_ACHIEVED = "/robot/achieved"
"""Named vector. The reference channels as the robot achieved them (IK forward kinematics)."""

ROBOT_UNDELAYED = "/robot/undelayed"
"""Named vector. The reference channels as the robot would achieve them with no delay:
the robot side driven by OPERATOR_REFERENCE directly (Table S2's non-delayed trajectory),
at the replay's ticks from the first operator sample to the last. Written with the IK."""

ROBOT_STATUS = "/robot/status"
"""RobotStatus. Fallen flag, foot contact forces, relaxed IK constraints."""

OPERATOR_FEEDBACK = "/operator/feedback"
"""Named vector. What the operator sees of the robot: ROBOT_ACHIEVED after the backward
channel and the jitter buffer; stamp = operator clock at display time."""

TF = "/tf"
"""TFMessage. The robot's moving links at each tick: ``world`` -> ``root_link`` (the
floating base), then every driven joint's parent link -> child link (the URDF's joints,
by pinocchio; teleoplog.control.link_tree). Logs of earlier versions held six frames
(root_link, hands, head, soles) each parented to ``world``."""

TF_STATIC = "/tf_static"
"""TFMessage. Transforms that do not change: the URDF's fixed joints (once, at the first
tick), as ROS publishes them; bag imports copy theirs."""

ROBOT_DESCRIPTION = "/robot_description"
"""std_msgs/String. The robot's URDF, its meshes by ``file://`` URIs (once, first tick)."""

CAMERA_PREFIX = "/robot/camera"
"""CompressedImage topics ``/robot/camera/<name>/compressed`` (simulated robot side)."""

OPERATOR_CAMERA_PREFIX = "/operator/camera"
"""CompressedImage topics ``/operator/camera/<name>/compressed``: the robot's video as the
operator sees it, after the backward delay and the jitter buffer (S7); stamp = display
time."""

MARKERS_TF = "/markers/tf"
"""TFMessage. The hands' and the CoM's positions of three streams as frames of their own,
parented to ``world`` (no rotation): ``ideal/<point>`` (OPERATOR_REFERENCE, operator time),
``predicted/<point>`` (PREDICTOR_PREDICTED, tick time) and ``seen/<point>``
(OPERATOR_FEEDBACK, display time), with points ``r_hand``, ``l_hand`` and ``com`` (the
CoM's ground projection, z = 0). Viewers draw them beside the robot."""
