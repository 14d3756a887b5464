# The documentation site: `pip install -e '.[docs]'`, then `.venv/bin/python -m mkdocs serve` (or `build`).
# Why MkDocs, and how its pieces fit: docs/development/docs-site.md. tests/test_docs_site.py builds it --strict.
site_name: Whole-arm rearrangement planning
site_description: >-
  Nonprehensile whole-arm rearrangement planning on physics manifolds (King et al., ICRA 2015), in Python
docs_dir: docs
site_dir: site
strict: true
exclude_docs: |
  hooks/
watch:                              # mkdocs serve rebuilds when the docstrings or the changelog change
  - planner
  - CHANGELOG.md

validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn

theme:
  name: material
  font: false                       # the system's fonts: a page needs no font server
  features:
    - navigation.sections
    - navigation.top
    - navigation.footer
    - search.highlight
    - content.code.copy
  palette:
    - scheme: default
      toggle: {icon: material/weather-night, name: Dark}
    - scheme: slate
      toggle: {icon: material/weather-sunny, name: Light}

nav:
  - Home: index.md
  - Getting started: getting-started.md
  - Guides:
      - guides/workbench.md
      - guides/scenes.md
      - guides/planners.md
      - guides/execution.md
      - guides/reproducing.md
      - guides/dask.md
      - guides/adding-a-planner.md
      - guides/own-arm.md
  - Concepts:
      - concepts/physics.md
      - concepts/collision.md
      - concepts/planner.md
  - Benchmarks and results:
      - benchmarks/index.md
      - benchmarks/results.md
  - API reference:
      - api/index.md
      - api/planner.md
      - api/scene.md
      - api/collision.md
      - api/physics.md
      - api/engine.md
      - api/planning.md
      - api/execution.md
      - api/experiments.md
      - api/cli.md
      - reference/settings.md
  - Development:
      - development/index.md
      - development/architecture.md
      - development/determinism.md
      - development/docs-site.md
  - Changelog: changelog.md

markdown_extensions:
  - admonition
  - attr_list
  - md_in_html
  - tables
  - footnotes
  - def_list
  - toc:
      permalink: true
  - pymdownx.details
  - pymdownx.superfences
  - pymdownx.highlight:
      anchor_linenums: true
  - pymdownx.inlinehilite
  - pymdownx.arithmatex:            # $...$ and $$...$$, typeset in the browser by MathJax
      generic: true
  - pymdownx.snippets:              # --8<-- "CHANGELOG.md": files from the repository's root
      base_path: ["."]
      check_paths: true

extra_css:
  - stylesheets/extra.css

extra_javascript:
  - javascripts/mathjax.js
  - https://cdn.jsdelivr.net/npm/mathjax@3/es5/tex-mml-chtml.js   # fetched by the reader's browser, not the build

hooks:
  - docs/hooks/settings_tables.py   # <!-- settings-table: planner.x.Settings --> markers become tables
  - docs/hooks/api_exports.py       # <!-- api-exports: planner --> becomes the table of planner.__all__
  - docs/hooks/commonmark_headings.py   # "#12 ..." at a line's start is text, as on GitHub

plugins:
  - search
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: ["."]
          options:
            extensions:
              - docs/hooks/rst_docstrings.py   # Sphinx roles, math and doctests in our docstrings, as Markdown
            docstring_style: google
            docstring_section_style: table
            show_source: false
            show_root_heading: true
            show_root_full_path: true
            show_symbol_type_heading: true
            show_symbol_type_toc: true
            heading_level: 2
            members_order: source
            merge_init_into_class: true
            separate_signature: true
            show_signature_annotations: true
            signature_crossrefs: true
            filters: ["!^_"]
