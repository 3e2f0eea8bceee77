"""World state and the frames passed between layers."""
