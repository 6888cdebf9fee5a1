"""The gallery: each scene of scenes/ rendered by Whitted and by Cycles side by side into
docs/gallery.md (gallery.py)."""
