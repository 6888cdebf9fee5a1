"""The interactive viewport's figures on the demo scene in the bpy wheel: re-export time,
time to each progressive level, and the main thread's longest stall."""
