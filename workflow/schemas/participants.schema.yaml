$schema: "https://json-schema.org/draft/2020-12/schema"
description: >-
  One row of a cohort's participants sheet (CSV), checked by elbowsim.io.sheets.read_participants. Cells are
  text; the number columns are converted first. Other columns are allowed and ignored. Documented in
  config/README.md ("The sheets").
type: object
required: [participant, age_years, sex, height_m, mass_kg, dominant_arm]
# Extra columns (notes, group labels) are a user's own business.
additionalProperties: true
properties:
  participant: {type: string, pattern: "^[A-Za-z0-9_-]+$", description: "participant id: letters, digits, _ and - (it names output folders)"}
  age_years: {type: number, minimum: 0, maximum: 120, description: age in years}
  sex: {type: string, enum: [M, F, X, m, f, x]}
  height_m: {type: number, minimum: 1.0, maximum: 2.5, description: "height in metres (is it in cm? give metres)"}
  mass_kg: {type: number, minimum: 20, maximum: 300, description: body mass in kg}
  dominant_arm: {type: string, enum: [right, left, Right, Left, RIGHT, LEFT]}
