"""Paper artifacts: tables and figures rendered from the runs, and the paper's published numbers."""
