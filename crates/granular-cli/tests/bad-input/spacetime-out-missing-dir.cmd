# command: granular spacetime --n 50 --out nowhere/st.png
# error: --out nowhere/st.png: nowhere is not a directory
