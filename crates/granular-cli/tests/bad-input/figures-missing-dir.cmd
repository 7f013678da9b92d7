# command: granular figures nowhere
# error: nowhere is not a run directory (no readable manifest.json)
