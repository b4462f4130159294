format: jb-book
root: book/intro
chapters:
  - file: book/infants
  - file: book/statistics
  - file: book/model
  - file: book/robot
  - file: book/experiment1
  - file: book/experiment2
  - file: book/scorecard
  - file: book/explorer
  - file: book/limitations
  - file: book/deviations
  - file: book/reproducing
  - file: book/results-keys
  - file: book/configuration
  - file: book/glossary
  - file: book/api
  - file: CHANGELOG
