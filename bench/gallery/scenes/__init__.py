"""The gallery's scenes, one module each (TITLE, CAPTION, build(sc)), which
bench/gallery/gallery.py finds by file; names starting with "_" are not scenes."""
