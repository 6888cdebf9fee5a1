# Open Job Description job: one task per frame, each rendering that frame's scene bundle
# (written by Blender: whitted.export_bundles) with the Whitted core, no Blender needed.
#   openjd run farm/whitted-frames.openjd.yaml -p Checkout=$PWD -p Bundles=$PWD/bundles \
#       -p Output=$PWD/out -p Frames=1-250
# Deadline Cloud submits the same file; docs/distributed.md has the details.
specificationVersion: jobtemplate-2023-09
name: Whitted frames {{Param.Frames}}
parameterDefinitions:
- name: Checkout
  type: PATH
  objectType: DIRECTORY
  dataFlow: IN
  description: The Whitted checkout on the worker (the folder holding core/).
- name: Bundles
  type: PATH
  objectType: DIRECTORY
  dataFlow: IN
  description: The folder of frame_####.whitted bundles.
- name: Output
  type: PATH
  objectType: DIRECTORY
  dataFlow: OUT
  description: Where frame_####.png goes.
- name: Frames
  type: STRING
  default: "1-250"
  description: Frames to render, e.g. 1-250 or 1,5,10-20.
- name: Python
  type: STRING
  default: python3
  description: The Python with the core's requirements installed.
- name: Threads
  type: INT
  default: 0
  description: Render threads per task (0 - every core of the worker).
jobEnvironments:
- name: WhittedCore
  variables:
    PYTHONPATH: "{{Param.Checkout}}"
steps:
- name: Render
  parameterSpace:
    taskParameterDefinitions:
    - name: Frame
      type: INT
      range: "{{Param.Frames}}"
  script:
    actions:
      onRun:
        command: "{{Param.Python}}"
        args:
        - "-m"
        - "core"
        - "distributed"
        - "--in-process"
        - "--quiet"
        - "--frames"
        - "{{Param.Bundles}}/frame_####.whitted"
        - "--frame"
        - "{{Task.Param.Frame}}"
        - "--threads"
        - "{{Param.Threads}}"
        - "-o"
        - "{{Param.Output}}/frame_####.png"
