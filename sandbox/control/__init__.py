"""Controllers: compiled numpy kernels (sandbox/core/jit.py), no PyBullet. They see the estimated state,
the reference and their own reference model, never the plant's truth."""
