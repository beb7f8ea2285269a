"""The LEGO build sheet: a catalog of real parts, snapping an evolved body to them, and the
sheet's outputs (bill of materials, LDraw model, top-view drawing, HTML and Markdown)."""
