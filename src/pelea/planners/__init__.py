"""Adapters that run PDDL planners as subprocesses and return their plans."""
