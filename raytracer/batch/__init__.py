"""Batch rendering: manifests of jobs, content hashes, skipping up-to-date outputs, resume."""
