"""Macro-action controllers for the physics twin (navigation, manipulation); they know MuJoCo, mink, OMPL and pinocchio, nothing about learning."""
