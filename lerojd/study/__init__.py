"""The study itself, torch-free: what the workflow plans and records (docs/architecture.md, section 2)."""
