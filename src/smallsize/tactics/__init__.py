"""Tactics: one module per tactic; a tactic is what one role does, built from skills."""
