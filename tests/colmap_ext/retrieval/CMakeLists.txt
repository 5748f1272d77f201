# tests for colmap_ext/retrieval
