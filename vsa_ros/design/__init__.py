"""Design tools on top of the model: YAML I/O, Chapter 2 optimisation, figures, CLI."""

__all__ = ['cli', 'optimize', 'params_io', 'plots']
