# The documentation site: pip install ".[docs]" && mkdocs build --strict (writes site/).
site_name: aalc-gym
site_description: Active ride control of the JEFF(B) air cushion landing craft
repo_url: https://github.com/aalc-gym/aalc-gym
edit_uri: ""
docs_dir: docs
site_dir: site
strict: true
theme:
  name: material
  features: [navigation.sections, navigation.top, content.code.copy]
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
            docstring_style: sphinx
            show_source: false
            show_root_heading: true
            show_submodules: true
            members_order: source
            filters: ["!^_"]
            heading_level: 2
validation:
  links:
    not_found: warn
    anchors: warn
    absolute_links: warn
    unrecognized_links: warn
nav:
  - Home: index.md
  - For RL researchers:
      - The environment card: env-card.md
      - The env's manual (JeffBEnv): api/env.md
      - Evaluation protocol, seeds, BNS and rliable: evaluation.md
      - Modelling choices of the environment: environment.md
  - For naval engineers:
      - The model: model.md
      - Validation against the paper, and results: results.md
      - The physics API, with examples: physics-api.md
  - Training guide: training.md
  - Run folders and trust: run-folders.md
  - Benchmark: benchmark.md
  - The demo: demo/demo.md
  - Lab notes: lab-notes.md
  - Architecture: architecture.md
  - Bad inputs: bad-inputs.md
  - Glossary: glossary.md
  - API reference:
      - aalc_gym (physics core): api/aalc_gym.md
      - aalc_gym.envs (environment): api/envs.md
      - agents: api/agents.md
