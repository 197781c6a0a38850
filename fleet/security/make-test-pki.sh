#!/bin/sh
# Makes a test PKI for DDS Security in DIR (default ./pki): a CA, identities coordinator, robot
# and operator signed by it, the governance and per-identity permissions signed by the CA (S/MIME),
# and in DIR/rogue/ the same layout from another CA (identities that must not be trusted).
# Test material only: keys are unencrypted and valid for ten years.
set -euf  # -f: no globbing, the topic pattern * stays literal
DIR=${1:-pki}
mkdir -p "$DIR"
DIR=$(cd "$DIR" && pwd)

# Topic rights: publish;subscribe lists (DDS topic names, fnmatch patterns).
rights() {
  case "$1" in
    coordinator) echo "*;*" ;;
    robot) echo "rt/digfleet/robot_state rt/digfleet/task_status rt/digfleet/heartbeat;rt/digfleet/assignment rt/digfleet/stop" ;;
    operator) echo "rt/digfleet/command;rt/digfleet/feedback rt/digfleet/robot_state rt/digfleet/task_status" ;;
  esac
}

topics_xml() {
  for t in $1; do printf '            <topic>%s</topic>\n' "$t"; done
}

make_pki() {
  out=$1
  cn=$2
  mkdir -p "$out"
  openssl req -x509 -newkey ec -pkeyopt ec_paramgen_curve:prime256v1 -nodes -days 3650 \
    -keyout "$out/ca_key.pem" -out "$out/ca_cert.pem" -subj "/C=NL/O=DiG-Fleet/CN=$cn" 2>/dev/null
  cat > "$out/governance.xml" <<XML
<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_governance.xsd">
  <domain_access_rules>
    <domain_rule>
      <domains><id_range><min>0</min><max>230</max></id_range></domains>
      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>
      <enable_join_access_control>true</enable_join_access_control>
      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>
      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>
      <rtps_protection_kind>NONE</rtps_protection_kind>
      <topic_access_rules>
        <topic_rule>
          <topic_expression>*</topic_expression>
          <enable_discovery_protection>true</enable_discovery_protection>
          <enable_liveliness_protection>true</enable_liveliness_protection>
          <enable_read_access_control>true</enable_read_access_control>
          <enable_write_access_control>true</enable_write_access_control>
          <metadata_protection_kind>ENCRYPT</metadata_protection_kind>
          <data_protection_kind>ENCRYPT</data_protection_kind>
        </topic_rule>
      </topic_access_rules>
    </domain_rule>
  </domain_access_rules>
</dds>
XML
  openssl smime -sign -in "$out/governance.xml" -text -out "$out/governance.p7s" \
    -signer "$out/ca_cert.pem" -inkey "$out/ca_key.pem"
  for id in coordinator robot operator; do
    openssl req -newkey ec -pkeyopt ec_paramgen_curve:prime256v1 -nodes \
      -keyout "$out/${id}_key.pem" -out "$out/$id.csr" -subj "/C=NL/O=DiG-Fleet/CN=$id" 2>/dev/null
    openssl x509 -req -in "$out/$id.csr" -CA "$out/ca_cert.pem" -CAkey "$out/ca_key.pem" \
      -CAcreateserial -days 3650 -out "$out/${id}_cert.pem" 2>/dev/null
    rm -f "$out/$id.csr"
    r=$(rights "$id")
    pub=${r%%;*}
    sub=${r#*;}
    cat > "$out/permissions_$id.xml" <<XML
<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_permissions.xsd">
  <permissions>
    <grant name="$id">
      <subject_name>CN=$id,O=DiG-Fleet,C=NL</subject_name>
      <validity><not_before>2020-01-01T00:00:00</not_before><not_after>2040-01-01T00:00:00</not_after></validity>
      <allow_rule>
        <domains><id_range><min>0</min><max>230</max></id_range></domains>
        <publish>
          <topics>
$(topics_xml "$pub")
          </topics>
          <partitions><partition>*</partition></partitions>
        </publish>
        <subscribe>
          <topics>
$(topics_xml "$sub")
          </topics>
          <partitions><partition>*</partition></partitions>
        </subscribe>
      </allow_rule>
      <default>DENY</default>
    </grant>
  </permissions>
</dds>
XML
    openssl smime -sign -in "$out/permissions_$id.xml" -text -out "$out/permissions_$id.p7s" \
      -signer "$out/ca_cert.pem" -inkey "$out/ca_key.pem"
  done
}

make_pki "$DIR" "DiG-Fleet Test CA"
make_pki "$DIR/rogue" "Rogue CA"
echo "$DIR"
