# The documentation site: `make docs` (mkdocs build --strict) writes it to site/;
# `.venv/bin/mkdocs serve` shows it while editing. tests/test_docs.py builds it too.
site_name: shaded
site_description: A web service that renders shaded images of 3D scenes.
docs_dir: docs
site_dir: site
strict: true

theme:
  name: material
  # Offline: no web fonts from a CDN; the system's fonts serve.
  font: false
  features:
    - navigation.sections
    - navigation.top
    - navigation.footer
    - toc.follow
    - content.code.copy
    - search.highlight
  palette:
    - scheme: default
      primary: blue grey
      accent: deep orange

hooks:
  - docs/hooks/generated.py

extra_css:
  - stylesheets/extra.css

# The hook's source is not a page, nor are the results files the hook includes in pages.
exclude_docs: |
  hooks/
  results/**/*.md

markdown_extensions:
  - toc:
      permalink: true
  - tables
  - admonition
  - attr_list
  - md_in_html
  - pymdownx.details
  - pymdownx.highlight
  - pymdownx.superfences
  - pymdownx.tabbed:
      alternate_style: true

validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn

nav:
  - Home: index.md
  - Getting started: getting-started.md
  - Scenes:
      - The scene format: scenes.md
      - Scene reference: reference/scene.md
      - Importing models: importing.md
      - Gallery: gallery.md
  - How it renders:
      - Lighting and decisions: lighting.md
      - Textures, bump and normal maps, cut-outs, blending: textures.md
      - Shadows: shadows.md
  - Accuracy: accuracy.md
  - Explaining a pixel: probe.md
  - Animations: animation.md
  - The equation in the playground: explain.md
  - Performance: performance.md
  - Running it:
      - Operations and limits: operations.md
      - Testing: testing.md
      - Deployment: deploy.md
      - Batch renders: batch.md
  - Architecture: architecture.md
