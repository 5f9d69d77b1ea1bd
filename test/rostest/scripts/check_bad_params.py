#!/usr/bin/python3
"""Reads /diagnostics until the three nodelets of bad_params.test have reported, then checks
that the misconfigured ones are ERROR and name each bad parameter, and the good one is not."""
import sys
import time
import unittest

import rospy
import rostest
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus


class BadParams(unittest.TestCase):
    def test_bad_parameters_are_named_and_refused(self):
        seen = {}

        def cb(msg):
            for s in msg.status:
                for name in ("bad_assembler", "bad_classifier", "good_assembler"):
                    if name in s.name:
                        seen[name] = s

        rospy.Subscriber("/diagnostics", DiagnosticArray, cb)
        deadline = time.time() + 40.0
        while len(seen) < 3 and time.time() < deadline and not rospy.is_shutdown():
            time.sleep(0.1)
        self.assertEqual(len(seen), 3, "diagnostics seen from: %s" % sorted(seen))
        bad = seen["bad_assembler"]
        self.assertEqual(bad.level, DiagnosticStatus.ERROR, bad.message)
        for param in ("mode", "scans_per_sweep", "min_scans_per_sweep"):
            self.assertIn("bad_assembler/" + param, bad.message)
        self.assertNotIn("tilt_hysteresis", bad.message)  # the good one is not blamed
        cls = seen["bad_classifier"]
        self.assertEqual(cls.level, DiagnosticStatus.ERROR, cls.message)
        self.assertIn("max_range", cls.message)
        good = seen["good_assembler"]
        self.assertNotEqual(good.level, DiagnosticStatus.ERROR, good.message)


if __name__ == "__main__":
    rospy.init_node("check_bad_params")
    rostest.rosrun("vegetation_nav", "bad_params", BadParams, sys.argv)
