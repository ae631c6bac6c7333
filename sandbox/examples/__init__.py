"""Examples of your own stages, declared in pyproject.toml (docs/guides/your-controller.md)."""
