site_name: flexshape
site_description: Command shaping with constrained peak acceleration for flexible machines
docs_dir: docs
site_dir: site
strict: true
exclude_docs: |
  _hooks/
hooks:
  - docs/_hooks/sphinx_roles.py   # Sphinx roles in the docstrings -> API cross-references

theme:
  name: material
  features:
    - navigation.sections
    - navigation.top
    - content.code.copy
    - search.highlight

nav:
  - Home: index.md
  - Getting started: getting-started.md
  - Concepts: concepts.md
  - Conventions: conventions.md
  - Guide:
      - Corrections to the thesis: corrections.md
      - The flexible-joint arm: robot.md
      - The sweep: sweep.md
      - Peer profile families: peers.md
      - The comparison: compare.md
      - Closer to the arm: fidelity.md
      - Several axes, waypoints and the path: motion.md
      - Future work, measured: future_work.md
      - Your own machine: plants.md
      - Modes from measurements: identify.md
      - Vibrations % and the recommendation: vibrations.md
      - Performance: performance.md
      - Reliability: reliability.md
  - API reference:
      - flexshape.profile: api/profile.md
      - flexshape.shaping: api/shaping.md
      - flexshape.families: api/families.md
      - flexshape.motion: api/motion.md
      - flexshape.plants: api/plants.md
      - flexshape.plants.arm: api/arm.md
      - flexshape.study: api/study.md
      - flexshape.identify: api/identify.md
      - flexshape.report: api/report.md
      - flexshape.validate: api/validate.md
      - flexshape.thesis: api/thesis.md

markdown_extensions:
  - admonition
  - attr_list
  - md_in_html
  - tables
  - toc:
      permalink: true
  - pymdownx.superfences
  - pymdownx.highlight:
      anchor_linenums: true
  - pymdownx.inlinehilite

plugins:
  - search
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [src]
          options:
            docstring_style: numpy
            docstring_section_style: table
            show_root_heading: true
            show_root_full_path: true
            show_submodules: true
            show_source: false
            show_signature_annotations: true
            separate_signature: true
            merge_init_into_class: true
            members_order: source
            heading_level: 2
            filters: ["!^_"]

validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn
