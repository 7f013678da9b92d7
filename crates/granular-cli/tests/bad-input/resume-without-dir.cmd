# command: granular run --resume
# error: --resume needs the run directory: --resume DIR (or --out DIR)
