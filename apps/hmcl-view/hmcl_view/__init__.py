"""hmcl-view: a live 3D viewer of hmcl's LCM traffic (Rerun)."""
