"""The accuracy study: error against time for every quality knob, Whitted against Cycles
(study.py runs it; the headline, light sampling and glossy samples are its parts)."""
