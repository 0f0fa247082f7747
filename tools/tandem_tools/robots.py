"""Robot YAMLs (config/robots/*.yaml) with their URDF models, in Pinocchio for kinematics.

Pinocchio's joint order is Tandem's (URDF depth-first, siblings in urdfdom's order), the order of
robot_state_t.joint_names.
"""
import glob
import os

import numpy as np
import pinocchio as pin

from tandem_tools.errors import InputError
from tandem_tools.inputs import Field


class Robot:
    def __init__(self, yaml_file):
        root = Field.load(yaml_file)
        self.file = yaml_file
        self.name = root["name"].string()
        urdf = root["urdf"].path_relative_to_file()
        if not os.path.isfile(urdf):
            root["urdf"].fail(f"no such file {urdf}")
        self.model = pin.buildModelFromUrdf(urdf)
        self.data = self.model.createData()
        self.joint_names = [self.model.names[j] for j in range(1, self.model.njoints)
                            if self.model.joints[j].nq > 0]
        self.tcp_frames = [f.string() for f in root["tcp_frames"].items()]
        for i, frame in enumerate(self.tcp_frames):
            if not self.model.existFrame(frame):
                root["tcp_frames"].items()[i].fail(f"'{frame}' is not a frame of {urdf}")
        self.home = self.positions(root["home"]) if root.has("home") else None
        self.platform_joints = [f.string() for f in root["platform_joints"].items()] \
            if root.has("platform_joints") else []

    def positions(self, field):
        """Joint positions (URDF order) from a YAML map giving every joint."""
        if not isinstance(field.value, dict):
            field.fail("expected a map of joint positions")
        unknown = sorted(set(field.value) - set(self.joint_names))
        if unknown:
            field.fail(f"'{unknown[0]}' is not a joint of robot '{self.name}'")
        return [field[name].number() for name in self.joint_names]

    def limits(self, name):
        """(lower, upper) of a joint with one coordinate."""
        j = self.model.getJointId(name)
        i = self.model.joints[j].idx_q
        return self.model.lowerPositionLimit[i], self.model.upperPositionLimit[i]

    def has_joints(self, joint_names):
        """Whether joint_names are this robot's joints, in any order."""
        return len(joint_names) == len(self.joint_names) and \
            set(joint_names) == set(self.joint_names)

    def kinematics(self, q):
        """Forward kinematics at joint values q in URDF order, for frame_position() and sticks()
        (continuous joints take (cos, sin) in Pinocchio's configuration)."""
        x = pin.neutral(self.model)
        for name, value in zip(self.joint_names, q):
            joint = self.model.joints[self.model.getJointId(name)]
            if joint.nq == 2:
                x[joint.idx_q:joint.idx_q + 2] = np.cos(value), np.sin(value)
            else:
                x[joint.idx_q] = value
        pin.framesForwardKinematics(self.model, self.data, x)

    def frame_position(self, frame):
        return self.data.oMf[self.model.getFrameId(frame)].translation.copy()

    def sticks(self):
        """Segments (start, end) joining each joint to its parent joint and each URDF link frame
        to its joint: the robot as a stick figure. The platform's joints (the YAML's
        platform_joints) move it over the floor from the world origin: no sticks."""
        oMi = self.data.oMi
        parents, names = self.model.parents, self.model.names
        segments = [(oMi[parents[j]].translation, oMi[j].translation)
                    for j in range(1, self.model.njoints)
                    if parents[j] > 0 and names[j] not in self.platform_joints]
        for f, frame in enumerate(self.model.frames):
            if frame.type == pin.FrameType.BODY and frame.parentJoint > 0:
                segments.append((oMi[frame.parentJoint].translation, self.data.oMf[f].translation))
        return [(a.copy(), b.copy()) for a, b in segments]


def load_robots(config_dir):
    """Every robot YAML (a YAML with a `urdf` key) below config_dir, by name."""
    robots = {}
    for file in sorted(glob.glob(os.path.join(config_dir, "**", "*.yaml"), recursive=True)):
        if Field.load(file).has("urdf"):
            robot = Robot(file)
            if robot.name in robots:
                raise InputError(f"{file}: field 'name': robot '{robot.name}' is also "
                                 f"{robots[robot.name].file}")
            robots[robot.name] = robot
    if not robots:
        raise InputError(f"{config_dir}: no robot YAML (a YAML with a 'urdf' key) found")
    return robots
