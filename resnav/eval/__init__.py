"""Evaluation: locomotion tracking (``loco``, ``play``) and the navigation test protocol of the paper.

Navigation (Sec. IV-C): ``course_env`` (the six test environments), ``settings`` (policies per
training seed and the Planner), ``runner`` (episodes), ``metrics``, ``stats``, ``report`` and
``figures`` (Table I, CSV/JSON, PNGs), ``nav`` (``resnav eval``) and ``demo`` (``resnav demo``).
"""
