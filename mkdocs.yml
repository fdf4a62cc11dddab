site_name: atmd-mujoco
site_description: A MuJoCo testbed for seismic structural control with an active tuned mass damper
docs_dir: docs
site_dir: build/site  # git-ignored (build/)
strict: true
theme:
  name: material
  features:
    - navigation.sections
    - content.code.copy
markdown_extensions:
  - tables
  - admonition
  - toc:
      permalink: true
  - pymdownx.superfences
plugins:
  - search
  - mkdocstrings:
      handlers:
        python:
          paths: [.]
          options:
            show_source: false
            docstring_style: google
            show_root_heading: true
            members_order: source
            filters: ["!^_"]
not_in_nav: |
  research/
nav:
  - Home: index.md
  - Set up and run: setup.md
  - What the output means: results.md
  - Opening a recording: recording.md
  - Exports, figure, OpenSees: exports.md
  - Options: options.md
  - Controllers: controllers.md
  - Buildings: buildings.md
  - Studies: studies.md
  - Record sets and suites: suites.md
  - Results:
      - suites: results/suites.md
      - suites_damage: results/suites_damage.md
      - ida: results/ida.md
  - IDA and fragility: ida.md
  - MPC:
      - Knowing the future: mpc_preview.md
      - MPC in detail: mpc.md
      - Tuning: mpc_tuning.md
  - The device as built: device.md
  - The lab's bridge: bridge.md
  - Interrupts, faults, input rules: interrupts.md
  - Benchmark: benchmark.md
  - The native loop: native_loop.md
  - Learning a controller: learning.md
  - The model: model.md
  - Layout: layout.md
  - Workspace and variables: workspace.md
  - API reference:
      - Commands: api/commands.md
      - Simulation and results: api/simulation.md
      - Building, records, device: api/model.md
      - Controllers: api/controllers.md
