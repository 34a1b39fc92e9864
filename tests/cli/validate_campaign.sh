#!/usr/bin/env bash
# Every committed campaign file validates: `navmc validate FILE --samples 3` exits 0 and its
# last line is "campaign OK", so a campaign file cannot rot behind a change of keys.
#
# usage: validate_campaign.sh NAVMC CAMPAIGN.toml
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
navmc="$1"
campaign="$2"

out="$("$navmc" validate "$campaign" --samples 3)"
printf '%s\n' "$out" | tail -n 1 | grep -qx 'campaign OK'
