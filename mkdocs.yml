site_name: snowslide
site_description: Roof snow that splits into blocks and slides off a roof
docs_dir: docs
strict: true
theme:
  name: material
  features:
    - navigation.sections
    - content.code.copy
exclude_docs: |
  hooks/
hooks:
  - docs/hooks/scenario_keys.py
validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn
markdown_extensions:
  - admonition
  - tables
  - toc:
      permalink: true
  - pymdownx.superfences
  - pymdownx.snippets:
      base_path: ["."]
      check_paths: true
plugins:
  - search
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [src]
          options:
            docstring_style: numpy
            show_source: false
            show_root_heading: true
            members_order: source
            heading_level: 2
nav:
  - Home: index.md
  - Using snowslide:
      - Scenarios: scenario.md
      - The run folder: run-folder.md
      - The default scene: default-scene.md
  - Capabilities:
      - Thaw: thaw.md
      - Roofs, houses and snow guards: roofs.md
      - Hazard and sweeps: hazard.md
      - The engineer's report: report.md
      - Calibration and the lab: calibration.md
      - Pictures and exports: exports.md
      - Performance: performance.md
      - A GPU backend (design note): gpu.md
  - The design:
      - Design: design.md
      - Fields of the State: fields.md
      - The laws: laws.md
      - Code style: style.md
      - Development: development.md
      - References: references.md
  - API reference:
      - Public API: api/index.md
      - Physics laws: api/physics.md
  - Changelog: changelog.md
