"""A ROS 2 node that runs a tauwatch detector on `sensor_msgs/msg/JointState` and publishes
its events (documented, not run in CI: it needs a ROS 2 installation with rclpy).

    source /opt/ros/jazzy/setup.bash
    python python/examples/ros2_node.py --config detector.toml \\
        --joints shoulder_pan_joint,shoulder_lift_joint,elbow_joint,wrist_1_joint,wrist_2_joint,wrist_3_joint

Each message's joints are put in the model's order by name (a driver may publish them in
any order). `Detector.step` then takes one sample with its header stamp. It runs at the
calibration's period: a repeated stamp is dropped, a short gap filled, a longer one restarts
the observers, and the node warns once when the states arrive at another rate. An event
(contact or collision, with its link and direction) is published as JSON on `~/events`.
`~/episodes` gets each closed episode. For a Universal Robots arm whose driver publishes
motor currents in `effort`, convert them first: τ = n_har · K_dri · i.
"""

import argparse
import json

import rclpy
from rclpy.node import Node
from sensor_msgs.msg import JointState
from std_msgs.msg import String

import tauwatch


class CollisionNode(Node):
    def __init__(self, detector: tauwatch.Detector, joints, topic: str):
        super().__init__("tauwatch")
        self.detector = detector
        self.joints = joints
        self.events = self.create_publisher(String, "~/events", 10)
        self.episodes = self.create_publisher(String, "~/episodes", 10)
        self.create_subscription(JointState, topic, self.on_state, 100)
        self.last_stamp = None
        self.warned = False

    def on_state(self, msg: JointState):
        try:
            index = [msg.name.index(j) for j in self.joints]
        except ValueError as e:
            self.get_logger().error(f"joint state without an arm joint: {e}")
            return
        stamp = msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9
        if self.last_stamp is not None and self.detector.dt and not self.warned:
            step = stamp - self.last_stamp
            if abs(step - self.detector.dt) > 0.1 * self.detector.dt:
                self.get_logger().warn(
                    f"joint states {step:.4f} s apart, calibrated at {self.detector.dt} s")
                self.warned = True
        self.last_stamp = stamp
        pick = lambda values: [values[i] for i in index]
        # None, one or (after a filled gap) several outputs; none while a detector with
        # [input] torque_delay holds the state until its torque arrives.
        for out in self.detector.step(stamp, pick(msg.position), pick(msg.velocity), pick(msg.effort)):
            if out.event is not None:
                self.events.publish(String(data=json.dumps(out.event)))
            if out.closed is not None:
                self.episodes.publish(String(data=json.dumps(out.closed)))
            if out.fault is not None:
                self.get_logger().warn(f"sample rejected: {out.fault}")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--config", required=True)
    ap.add_argument("--joints", required=True, help="the model's joint names, comma separated")
    ap.add_argument("--topic", default="/joint_states")
    args = ap.parse_args()
    rclpy.init()
    node = CollisionNode(tauwatch.Detector.from_toml(args.config), args.joints.split(","), args.topic)
    try:
        rclpy.spin(node)
    finally:
        node.destroy_node()
        rclpy.shutdown()


if __name__ == "__main__":
    main()
