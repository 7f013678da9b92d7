# command: granular spacetime --n 50 --out good.toml/st.png
# error: --out good.toml/st.png: good.toml is not a directory
