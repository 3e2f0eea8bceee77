"""Skills: small explicit state machines that tactics combine (go to, approach, kick, ...)."""
