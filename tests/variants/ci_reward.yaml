# CI: a tiny variant that changes MAGAIL's reward form only, so it shares the CI study's experts, demonstrations and IPPO and BC runs and retrains the MAGAIL runs alone.
magail:
  reward_form: negative
