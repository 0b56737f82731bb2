$schema: "https://json-schema.org/draft/2020-12/schema"
description: >
  The granflow study. The shape is checked here; every parameter value is checked by
  granflow_wf.params, which names the key and what it allows.
type: object
required: [profile, profiles]
additionalProperties: false
properties:
  profile:
    type: string
    pattern: "^[A-Za-z0-9_]+$"
    description: which entry of `profiles` to run
  profiles:
    type: object
    additionalProperties:
      type: object
      propertyNames:
        enum: [couette, collision]
      additionalProperties:
        type: object
        additionalProperties: false
        properties:
          fixed:
            type: object
            propertyNames: {pattern: "^[A-Za-z_][A-Za-z0-9_]*$"}
            additionalProperties: {type: [number, string]}
          sweep:
            type: object
            propertyNames: {pattern: "^[A-Za-z_][A-Za-z0-9_]*$"}
            additionalProperties:
              type: array
              minItems: 1
              items: {type: [number, string]}
