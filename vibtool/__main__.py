"""``python -m vibtool``: the same as the ``vibtool`` command."""

from .cli import main

if __name__ == "__main__":
    main()
