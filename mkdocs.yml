# The documentation site: python -m mkdocs build --strict (tests/test_docs_site.py builds it)
site_name: tibm
site_description: Flexible filaments in shear flow by the immersed boundary method, in Taichi
docs_dir: docs
site_dir: build/site
nav:
  - Home: index.md
  - Tutorial: tutorial.md
  - Examples gallery: gallery.md
  - Using it:
      - Scenes: scenes.md
      - The run folder: run-format.md
      - Python interface: api.md
      - Analysis: analysis.md
      - Sweeps and the study: sweeps.md
      - Predicting the orbit class: ml.md
  - How it works:
      - Method: method.md
      - Validation: validation.md
      - Performance: performance.md
      - The code: code.md
validation:
  # pages link to files of the repository outside docs/ (the scenes, the committed reports, the
  # README); the site cannot hold them, and tests/test_readme.py checks that every one exists
  links:
    not_found: info
    unrecognized_links: info
    anchors: warn
hooks:
  - docs/_hooks/repository_files.py
exclude_docs: |
  _hooks/
