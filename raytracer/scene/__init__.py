"""The scene DAG (nodes, materials, lights) and its flattening into instances for the core."""
