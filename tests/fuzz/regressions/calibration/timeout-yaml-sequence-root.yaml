%YAML:1.0
---
  - a
-xx
-a
