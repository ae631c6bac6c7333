"""Examples of your own stages, declared in pyproject.toml (docs/your-controller.md)."""
