"""Truth: the simulator. Ray casting, sensors, kinematics, the loop and its stop rule.

It owns the ground truth of a run and is the only place (with the evaluator) that reads it.
"""
