"""`python -m experiments.reproduce STAGE ...`"""

from experiments.reproduce.cli import main

main()
