"""The dual cycle: memory, the goal graph, the trace, the world, and the two levels' phases.

`object/` holds the object level's phases (Simulate, Perceive, Interpret (β),
Evaluate, Intend, Plan (φ), Act (γ)); `meta/` the meta level's (Monitor,
Interpret, Evaluate, Intend, Plan, Control).  `agent.Agent` steps both.
"""
