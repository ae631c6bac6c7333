"""Controllers: pure numpy, no PyBullet. They see measured state and their own reference model."""
