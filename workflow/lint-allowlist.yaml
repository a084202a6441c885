# `snakemake --lint` findings we accept, with the reason. Any other finding fails `make lint` (and CI).
- finding: "Specify a conda environment or container for each rule."
  reason: >-
    Every rule runs in the one virtual environment that `make setup` builds from the hashed
    requirements.lock; the software of each step is documented there (and its versions are printed in
    the report). No conda or container is used.
