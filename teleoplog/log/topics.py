"""Topic names of teleoplog logs (see docs/log-format.md for types, stamps and units)."""

OPERATOR_REFERENCE = "/operator/reference"
"""ReferenceVector. The ideal (non-delayed) retargeted operator stream; stamp = operator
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
"""ReferenceVector. The latest received observation y(t - tau_f) at each tick."""

PREDICTOR_PREDICTED = "/predictor/predicted"
"""ReferenceVector. The raw prediction y_hat(t + tau_b) before blending (S26)."""

CONTROLLER_REFERENCE = "/controller/reference"
"""ReferenceVector. The blended reference sent to the controller (S27/S29)."""

ROBOT_ACHIEVED = "/robot/achieved"
"""ReferenceVector. The reference channels as the robot achieved them (IK forward kinematics)."""

ROBOT_UNDELAYED = "/robot/undelayed"
"""ReferenceVector. The reference channels as the robot would achieve them with no delay:
the robot side driven by OPERATOR_REFERENCE directly (Table S2's non-delayed trajectory),
at the replay's ticks from the first operator sample to the last. Written with the IK."""

ROBOT_STATUS = "/robot/status"
"""RobotStatus. Fallen flag, foot contact forces, relaxed IK constraints."""

OPERATOR_FEEDBACK = "/operator/feedback"
"""ReferenceVector. What the operator sees of the robot: ROBOT_ACHIEVED after the backward
channel and the jitter buffer; stamp = operator clock at display time."""

TF = "/tf"
"""TFMessage. Robot frames (root_link, hands, head, soles) in the world frame."""

TF_STATIC = "/tf_static"
"""TFMessage. Transforms that do not change (as ROS publishes them; bag imports)."""

CAMERA_PREFIX = "/robot/camera"
"""CompressedImage topics ``/robot/camera/<name>/compressed`` (simulated robot side)."""

OPERATOR_CAMERA_PREFIX = "/operator/camera"
"""CompressedImage topics ``/operator/camera/<name>/compressed``: the robot's video as the
operator sees it, after the backward delay and the jitter buffer (S7); stamp = display
time."""
