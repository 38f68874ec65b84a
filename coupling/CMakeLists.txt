# coupling/: the RVE-backed MPM material (next issue).
