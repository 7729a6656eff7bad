"""``python -m flexshape.cli``: the same as the ``flexshape`` console script."""

from flexshape.cli import main

if __name__ == "__main__":  # pragma: no cover
    main()
