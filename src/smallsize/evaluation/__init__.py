"""World-state evaluation: free angles, pass fields, predicates."""
