"""Examples shipped with the package (workspace.examples_dir): roof_pd.py, a controller of your own as a file to copy;
remote_pd.c, the bridge's C client; measure_ctrl_c.py, the Ctrl-C measurement of docs/interrupts.md."""
