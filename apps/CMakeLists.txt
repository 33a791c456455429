# One thin main per executable (added by the issues that build the tools).
